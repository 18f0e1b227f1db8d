#include "author/capture_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "author/ball.h"

namespace relight::author {

namespace fs = std::filesystem;

namespace {

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// State of one manifest being written.
struct Writer {
  const InitOptions& o;
  InitResult r;
  std::string& y = r.yaml;

  std::string rel(const Picture& p) const {
    const fs::path base = fs::absolute(o.manifest).parent_path();
    return fs::absolute(p.path).lexically_normal().lexically_relative(base).generic_string();
  }
  void decide(std::string item, std::string group, std::string what, std::string value,
              std::string why) {
    for (const Decision& d : r.decisions)
      if (d.item == item && d.what == what) return;  // a bracket listed for the probe too
    r.decisions.push_back({std::move(item), std::move(group), std::move(what), std::move(value),
                           std::move(why)});
  }

  /// "{image: 'x', shutter: '1/60'}  # found: ..." for one bracket (no newline).
  std::string bracket(const Picture& p, const std::string& group, std::string& comment) {
    if (p.hdr) {
      decide(p.name, group, "bracket", "1 s", "an HDR picture: radiance as stored");
      comment = "found: an HDR picture (radiance as stored; shutter 1 s by convention)";
      return fmt::format("{{image: {}, shutter: 1}}", quote(rel(p)));
    }
    const ShutterGuess s = shutter_of(p);
    if (!s.seconds) {
      ++r.todos;
      decide(p.name, group, "bracket", "TODO", "no exposure time in its metadata");
      comment = fmt::format("TODO: the exposure time of {} (it has none in its metadata), "
                            "like 1/60 or 2s",
                            p.name);
      return fmt::format("{{image: {}, shutter: TODO}}", quote(rel(p)));
    }
    const std::string t = shutter_text(*s.seconds);
    decide(p.name, group, "bracket", t + " s", s.source);
    comment = "found: " + s.source;
    return fmt::format("{{image: {}, shutter: '{}'}}", quote(rel(p)), t);
  }

  void brackets(const std::vector<const Picture*>& list, const std::string& group,
                const std::string& indent) {
    for (const Picture* p : list) {
      std::string c;
      const std::string b = bracket(*p, group, c);
      y += fmt::format("{}- {}  # {}\n", indent, b, c);
    }
  }

  void exposure_settings(const ConditionGuess& c) {
    const Picture& p = *c.brackets.front();
    if (p.hdr) return;
    const std::string source = p.format == "raw" ? "RAW metadata" : "EXIF";
    if (p.exif.f_number) {
      y += fmt::format("    aperture: f/{:g}  # found: {} of {}\n", *p.exif.f_number, source,
                       p.name);
      decide(c.id, c.id, "aperture", fmt::format("f/{:g}", *p.exif.f_number), source);
    } else {
      y += "    # aperture: none in EXIF (f/1 is assumed: every condition alike)\n";
    }
    if (p.exif.iso) {
      y += fmt::format("    iso: {:g}  # found: {} of {}\n", *p.exif.iso, source, p.name);
      decide(c.id, c.id, "iso", fmt::format("{:g}", *p.exif.iso), source);
    } else {
      y += "    # iso: none in EXIF (ISO 100 is assumed: every condition alike)\n";
    }
  }

  /// "circle: [..]" and its comment for the ball in `p`.
  std::pair<std::string, std::string> circle(const Picture& p, const std::string& group) {
    std::string why = "ball finding not asked for (--no-ball)";
    if (o.find_balls)
      if (auto b = find_ball(p, why)) {
        const std::string v = fmt::format("[{:g}, {:g}, {:g}]", b->cx, b->cy, b->r);
        decide(p.name, group, "ball",
               fmt::format("({:g}, {:g}) r {:g}", b->cx, b->cy, b->r),
               fmt::format("{}, confidence {:.2f}", b->how, b->confidence));
        return {"circle: " + v,
                fmt::format("found: ball at ({:g}, {:g}) r {:g}, confidence {:.2f} ({})", b->cx,
                            b->cy, b->r, b->confidence, b->how)};
      }
    ++r.todos;
    decide(p.name, group, "ball", "TODO", why);
    return {"circle: TODO",
            fmt::format("TODO: the mirror ball's circle [cx, cy, r] in pixels of {} ({})", p.name,
                        why)};
  }

  void probe(const ConditionGuess& c) {
    const std::vector<const Picture*>& pics = c.probe.empty() ? c.brackets : c.probe;
    const Picture& shown = *pics[pics.size() / 2];
    auto [circ, comment] = circle(shown, c.id);
    const bool found = circ.find("TODO") == std::string::npos;
    if (pics.size() == 1 || (!found && c.probe.empty())) {
      // No ball seen in the object's pictures: one picture and a TODO, or no probe at all.
      if (!found && c.probe.empty()) comment += "; or delete this line if there is no ball";
      y += fmt::format("    probe: {{image: {}, {}}}  # {}\n", quote(rel(shown)), circ, comment);
      return;
    }
    y += fmt::format("    probe:  # {}\n", c.probe.empty() ? "the ball in the object's pictures"
                                                           : "the ball photographed apart");
    y += fmt::format("      {}  # {}\n", circ, comment);
    y += "      brackets:\n";
    brackets(pics, c.id, "        ");
  }

  void conditions(const Grouping& g) {
    y += "conditions:\n";
    for (std::size_t i = 0; i < g.conditions.size(); ++i) {
      const ConditionGuess& c = g.conditions[i];
      y += fmt::format("  - id: {}  # found: {}\n", c.id, c.grouped_by);
      decide(c.id, c.id, "condition", fmt::format("{} picture(s)", c.brackets.size()),
             c.grouped_by);
      if (i == 0) {
        y += "    role: reference  # guess: the first condition; every other is scaled to it\n";
        decide(c.id, c.id, "role", "reference", "guess: the first condition");
      }
      y += "    brackets:\n";
      brackets(c.brackets, c.id, "      ");
      exposure_settings(c);
      probe(c);
    }
  }
};

/// A text file of `count` light directions next to the pictures (DIR or its parent): its
/// first line is the count, then `count` lines of three numbers.
std::optional<fs::path> find_directions(const fs::path& dir, std::size_t count) {
  for (const fs::path& d : {dir, dir.parent_path()}) {
    std::error_code ec;
    std::vector<fs::path> txt;
    for (const auto& e : fs::directory_iterator(d, ec))
      if (e.is_regular_file() && e.path().extension() == ".txt") txt.push_back(e.path());
    std::sort(txt.begin(), txt.end());
    for (const fs::path& f : txt) {
      std::ifstream in(f);
      std::size_t n = 0;
      if (!(in >> n) || n != count) continue;
      std::size_t rows = 0;
      for (double a, b, c; rows < n && (in >> a >> b >> c);) ++rows;
      if (rows == n) return f;
    }
  }
  return std::nullopt;
}

/// The camera response: implied for RAW brackets, calibrated for 8/16-bit brackets.
void camera(Writer& w, const Grouping& g) {
  bool raw = false, coded = false;
  std::size_t most = 0;
  for (const ConditionGuess& c : g.conditions) {
    most = std::max(most, c.brackets.size());
    for (const Picture* p : c.brackets) (p->format == "raw" ? raw : coded) |= !p->hdr;
  }
  if (raw && !coded) {
    w.y += "# camera.response: linear, implied by the RAW brackets (read linear)\n";
    w.decide("camera", "", "response", "linear", "implied by RAW brackets");
  } else if (coded && most >= 2) {
    w.y += "camera:\n  response: calibrate  # guess: 8/16-bit brackets of unknown response: "
           "recovered from the brackets (srgb if the camera wrote sRGB JPEGs)\n";
    w.decide("camera", "", "response", "calibrate", "guess: 8/16-bit brackets");
  }
}

void light_stage(Writer& w, const Grouping& g) {
  const LightStageGuess& ls = *g.light_stage;
  std::string& y = w.y;
  y += "light_stage:\n";
  const fs::path base = fs::absolute(w.o.manifest).parent_path();
  if (auto f = find_directions(w.o.dir, ls.images.size())) {
    const std::string rel = fs::absolute(*f).lexically_normal().lexically_relative(base).generic_string();
    y += fmt::format("  directions: {}  # found: {} directions, as many as the pictures\n",
                     quote(rel), ls.images.size());
    w.decide(f->filename().string(), "light stage", "directions", rel,
             fmt::format("{} directions, as many as the pictures", ls.images.size()));
    y += "  convention: from_object  # guess: vectors from the object toward each light "
         "(toward_object if they point at the object)\n";
  } else {
    ++w.r.todos;
    y += fmt::format(
        "  directions: TODO  # TODO: a text file of the {} light directions: the count, then "
        "one 'x y z' line per picture\n",
        ls.images.size());
    w.decide("directions", "light stage", "directions", "TODO", "no directions file found");
  }
  if (!ls.pattern.empty()) {
    const std::string pat =
        (fs::absolute(ls.images.front()->path).parent_path().lexically_normal() / ls.pattern)
            .lexically_relative(base)
            .generic_string();
    y += fmt::format("  pattern: {}  # found: {}\n  count: {}\n  start: {}\n", quote(pat),
                     ls.grouped_by, ls.images.size(), ls.start);
  } else {
    y += fmt::format("  images:  # found: {}\n", ls.grouped_by);
    for (const Picture* p : ls.images) y += fmt::format("    - {}\n", quote(w.rel(*p)));
  }
  for (const Picture* p : ls.images)
    w.decide(p->name, "light stage", "light", "", ls.grouped_by);
  if (!ls.images.empty() && !ls.images.front()->hdr)
    y += "  gamma: 2.2  # guess: 8-bit pictures with a display gamma (1 if they are linear)\n";
}

}  // namespace

std::string shutter_text(double t) {
  if (t < 1.0) {
    const double n = 1.0 / t;
    if (std::abs(n - std::round(n)) <= 0.005 * n) return fmt::format("1/{:g}", std::round(n));
  }
  return fmt::format("{:.6g}", t);
}

InitResult write_init_manifest(const Grouping& g, const InitOptions& o) {
  Writer w{o, {}};
  std::string& y = w.y;
  std::size_t pictures = g.object_mask ? 1 : 0;
  for (const auto& c : g.conditions) pictures += c.brackets.size() + c.probe.size();
  if (g.light_stage) pictures += g.light_stage->images.size();
  const char* kind = o.kind == CaptureKind::light_stage ? "light_stage"
                     : o.kind == CaptureKind::free_form ? "free_form"
                                                        : "office_room";
  std::string name = fs::absolute(o.dir).lexically_normal().filename().string();
  if (name.empty()) name = "capture";
  y += fmt::format("# Written by `relight-pipeline init` from {} pictures of {} (kind {}).\n",
                   pictures, o.dir.string(), kind);
  y += "# '# found:' and '# guess:' mark what init read or guessed: check them. A TODO value\n";
  y += "# must be replaced: `relight-pipeline validate` reports each at its line until then.\n";
  y += fmt::format("#   relight-pipeline run pipelines/{}.yaml --capture {} --out out/\n", kind,
                   o.manifest.filename().string());
  y += fmt::format("capture: {}\n", quote(name));
  y += fmt::format("description: {}\n",
                   quote(fmt::format("{} pictures of {}, grouped by relight-pipeline init",
                                     pictures, name)));
  if (g.object_mask) {
    y += fmt::format("object_mask: {}  # found: named like a mask\n", quote(w.rel(*g.object_mask)));
    w.decide(g.object_mask->name, "", "object_mask", w.rel(*g.object_mask), "named like a mask");
  }
  if (g.light_stage) {
    light_stage(w, g);
  } else {
    camera(w, g);
    w.conditions(g);
  }
  return w.r;
}

std::string decision_table(const std::vector<Decision>& rows) {
  std::vector<std::array<std::string, 5>> cells = {{"item", "group", "what", "value", "why"}};
  for (const Decision& d : rows) cells.push_back({d.item, d.group, d.what, d.value, d.why});
  std::array<std::size_t, 5> width{};
  for (const auto& row : cells)
    for (std::size_t k = 0; k < 5; ++k) width[k] = std::max(width[k], row[k].size());
  std::string out;
  for (const auto& row : cells) {
    std::string line;
    for (std::size_t k = 0; k < 5; ++k)
      line += k + 1 < 5 ? fmt::format("{:<{}}  ", row[k], width[k]) : row[k];
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  return out;
}

}  // namespace relight::author
