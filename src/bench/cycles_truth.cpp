// Rendering, reading and scoring the Blender Cycles truth of `bench accuracy` (cycles_truth.h).
#include "bench/cycles_truth.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/files.h"
#include "core/hash.h"
#include "io/image_io.h"
#include "math/nnls.h"

namespace relight::bench::cycles {
namespace {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Indices of the mask's object pixels.
std::vector<std::size_t> object_pixels(const Image& mask) {
  std::vector<std::size_t> px;
  for (std::size_t p = 0; p < mask.pixel_count(); ++p)
    if (mask.data[p * static_cast<std::size_t>(mask.channels)] > 0.5f) px.push_back(p);
  return px;
}

double value(const Image& im, std::size_t p, int c) {
  return im.data[p * static_cast<std::size_t>(im.channels) + static_cast<std::size_t>(c)];
}

void check_size(const Image& im, const Image& mask, const std::string& what) {
  if (!im.same_size(mask) || im.channels < 3)
    fail("bench accuracy: {} is {}x{}x{}, the truth's mask {}x{} (RGB expected)", what, im.width,
         im.height, im.channels, mask.width, mask.height);
}

}  // namespace

fs::path rendered_scene(const Renderer& r, const fs::path& scene_file) {
  if (!fs::is_regular_file(scene_file))
    fail("bench accuracy: scene description {} is not a file", scene_file.string());
  std::string key_text = read_file_text(scene_file);
  std::vector<fs::path> scripts;
  for (const auto& f : fs::directory_iterator(r.scripts))
    if (f.path().extension() == ".py") scripts.push_back(f.path());
  if (scripts.empty())
    fail("bench accuracy: no Cycles scripts in {} (give --scripts DIR)", r.scripts.string());
  std::sort(scripts.begin(), scripts.end());
  for (const auto& s : scripts) key_text += s.filename().string() + read_file_text(s);
  const std::string key = core::hash_text(key_text).substr(0, 16);
  const fs::path dir = r.cache / (scene_file.stem().string() + "-" + key);
  if (fs::is_regular_file(dir / "truth" / "cycles_truth.json")) return dir;
  fs::create_directories(r.cache);
  const fs::path tmp = r.cache / fmt::format(".{}-{}.tmp{}", scene_file.stem().string(), key,
                                             static_cast<long>(::getpid()));
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  const std::string cmd = fmt::format(
      "{} -b --factory-startup --python {} -- --scene {} --out {} > {} 2>&1",
      shell_quote(r.blender), shell_quote((r.scripts / "render.py").string()),
      shell_quote(fs::absolute(scene_file).string()), shell_quote(tmp.string()),
      shell_quote((tmp / "blender.log").string()));
  std::fprintf(stderr, "bench accuracy: rendering %s with Cycles (log %s)\n",
               scene_file.string().c_str(), (dir / "blender.log").string().c_str());
  const int rc = std::system(cmd.c_str());
  if (rc != 0 || !fs::is_regular_file(tmp / "truth" / "cycles_truth.json"))
    fail("bench accuracy: Blender failed on {} (exit {}); see {}", scene_file.string(), rc,
         (tmp / "blender.log").string());
  fs::remove_all(dir, ec);
  fs::rename(tmp, dir);
  return dir;
}

Truth read_truth(const fs::path& dir) {
  const auto j = nlohmann::json::parse(read_file_text(dir / "truth" / "cycles_truth.json"));
  Truth t;
  t.rotations_deg = j.at("rotations_deg").get<std::vector<double>>();
  t.linear_scale = j.at("linear_scale").get<double>();
  t.noise = j.value("noise_relative_rms", NAN);
  t.samples = j.at("samples").get<int>();
  t.mask = io::read_image(dir / j.at("mask").get<std::string>());
  for (const auto& e : j.at("envmaps")) {
    EnvTruth et;
    et.name = e.at("name").get<std::string>();
    et.file = e.at("file").get<std::string>();
    for (const auto& f : e.at("frames")) {
      et.frames.push_back(io::read_image(dir / f.get<std::string>()));
      check_size(et.frames.back(), t.mask, (dir / f.get<std::string>()).string());
    }
    t.envs.push_back(std::move(et));
  }
  return t;
}

Score score(const std::vector<Image>& frames, const Truth& truth, std::size_t env) {
  const EnvTruth& et = truth.envs.at(env);
  if (frames.size() != et.frames.size())
    fail("bench accuracy: {} frames for {} rotations of {}", frames.size(), et.frames.size(),
         et.name);
  const std::vector<std::size_t> px = object_pixels(truth.mask);
  double ft = 0.0, ff = 0.0, tt = 0.0, fs = 0.0, ts = 0.0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    check_size(frames[k], truth.mask, "a relit frame of " + et.name);
    for (std::size_t p : px)
      for (int c = 0; c < 3; ++c) {
        const double f = value(frames[k], p, c);
        const double t = truth.linear_scale * value(et.frames[k], p, c);
        ft += f * t;
        ff += f * f;
        tt += t * t;
        fs += f;
        ts += t;
      }
  }
  const double s = ff > 0.0 ? ft / ff : 0.0;
  Score sc;
  sc.brightness = tt > 0.0 ? ft / tt : NAN;
  sc.best_scale = s;
  sc.mean_ratio = ts != 0.0 ? fs / ts : NAN;
  // Pooled over the frames: ||f - t||^2 = ff - 2 ft + tt, and with f scaled by s.
  sc.absolute = std::sqrt(std::max(0.0, ff - 2.0 * ft + tt) / tt);
  sc.scaled = std::sqrt(std::max(0.0, s * s * ff - 2.0 * s * ft + tt) / tt);
  return sc;
}

double basis_limit(const std::vector<Image>& basis, const Truth& truth, std::size_t env) {
  return basis_limit_score(basis, truth, env).absolute;
}

Score basis_limit_score(const std::vector<Image>& basis, const Truth& truth, std::size_t env) {
  const EnvTruth& et = truth.envs.at(env);
  const std::vector<std::size_t> px = object_pixels(truth.mask);
  const int n = static_cast<int>(basis.size());
  const auto un = static_cast<std::size_t>(n);
  if (n == 0) fail("bench accuracy: an empty basis");
  for (const Image& b : basis) check_size(b, truth.mask, "a basis image");
  // Per channel (the pipeline's weights are per light and channel): G_c = A_c^T A_c over the
  // object's pixels.
  std::vector<std::vector<double>> g(3, std::vector<double>(un * un, 0.0));
  for (int c = 0; c < 3; ++c)
    for (int a = 0; a < n; ++a)
      for (int b = a; b < n; ++b) {
        double s = 0.0;
        for (std::size_t p : px) s += value(basis[a], p, c) * value(basis[b], p, c);
        g[c][a * un + b] = g[c][b * un + a] = s;
      }
  double err_sum = 0.0, tt_sum = 0.0, pt_sum = 0.0, ps_sum = 0.0, ts_sum = 0.0;
  std::vector<double> col_sum(un, 0.0);  // per channel, below
  for (const Image& t : et.frames) {
    double err = 0.0, tt = 0.0;
    for (int c = 0; c < 3; ++c) {
      std::vector<double> h(un, 0.0);
      double ttc = 0.0;
      for (int a = 0; a < n; ++a)
        for (std::size_t p : px) h[a] += value(basis[a], p, c) * value(t, p, c);
      for (std::size_t p : px) ttc += value(t, p, c) * value(t, p, c);
      const math::NnlsResult r = math::nnls_normal(g[c], h, n, 0.0, 50 * n);
      for (int a = 0; a < n; ++a) {
        double s = 0.0;
        for (std::size_t p : px) s += value(basis[a], p, c);
        col_sum[static_cast<std::size_t>(a)] = s;
      }
      for (std::size_t p : px) ts_sum += value(t, p, c);
      // ||A x - t||^2 = x^T G x - 2 h^T x + t^T t.
      double e = ttc;
      for (std::size_t a = 0; a < un; ++a) {
        pt_sum += h[a] * r.x[a];
        ps_sum += col_sum[a] * r.x[a];
        e -= 2.0 * h[a] * r.x[a];
        for (std::size_t b = 0; b < un; ++b) e += r.x[a] * g[c][a * un + b] * r.x[b];
      }
      err += std::max(0.0, e);
      tt += ttc;
    }
    err_sum += err;
    tt_sum += tt;
  }
  Score sc;
  sc.absolute = sc.scaled = std::sqrt(err_sum / tt_sum);
  sc.brightness = tt_sum > 0.0 ? pt_sum / tt_sum : NAN;
  sc.best_scale = 1.0;
  sc.mean_ratio = ts_sum != 0.0 ? ps_sum / ts_sum : NAN;
  return sc;
}

}  // namespace relight::bench::cycles
