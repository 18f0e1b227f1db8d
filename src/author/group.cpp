#include "author/group.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

namespace relight::author {

namespace fs = std::filesystem;

namespace {

bool is_sep(char c) { return c == '_' || c == '-' || c == '.' || c == ' '; }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_mask(const Picture& p) { return lower(p.name).find("mask") != std::string::npos; }

/// "lamp_ball" -> "lamp" (and true) for a probe picture's prefix.
bool probe_owner(const std::string& prefix, std::string& owner) {
  for (const char* tag : {"ball", "probe", "sphere"}) {
    const std::string t = tag, p = lower(prefix);
    if (p.size() >= t.size() && p.compare(p.size() - t.size(), t.size(), t) == 0) {
      owner = prefix.substr(0, prefix.size() - t.size());
      while (!owner.empty() && is_sep(owner.back())) owner.pop_back();
      return true;
    }
  }
  return false;
}

/// A condition id from a prefix ([A-Za-z0-9_.-]+).
std::string id_of(const std::string& prefix, std::size_t index) {
  std::string id;
  for (char c : prefix) id += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' ||
                               c == '-') ? c : '_';
  return id.empty() ? fmt::format("condition_{}", index + 1) : id;
}

/// The integer in `p`'s stem after the prefix, or -1.
long index_in_name(const Picture& p) {
  const std::string stem = fs::path(p.name).stem().string();
  std::size_t e = stem.size();
  while (e > 0 && std::isdigit(static_cast<unsigned char>(stem[e - 1]))) --e;
  if (e == stem.size()) return -1;
  return std::stol(stem.substr(e, 9));
}

bool same_exposure(const Picture& a, const Picture& b) {
  const ShutterGuess x = shutter_of(a), y = shutter_of(b);
  return x.seconds && y.seconds && std::abs(*x.seconds - *y.seconds) <= 0.01 * *y.seconds;
}

std::vector<ConditionGuess> by_name(const std::vector<const Picture*>& pics) {
  std::map<std::string, ConditionGuess> groups;
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Picture*>> probes;
  for (const Picture* p : pics) {
    const std::string prefix = name_prefix(p->name);
    std::string owner;
    if (probe_owner(prefix, owner) && !owner.empty()) {
      probes[owner].push_back(p);
      continue;
    }
    if (!groups.count(prefix)) order.push_back(prefix);
    groups[prefix].brackets.push_back(p);
  }
  std::vector<ConditionGuess> out;
  for (const std::string& prefix : order) {
    ConditionGuess g = groups[prefix];
    g.id = id_of(prefix, out.size());
    g.grouped_by = fmt::format("name prefix '{}'", prefix);
    std::stable_sort(g.brackets.begin(), g.brackets.end(),
                     [](const Picture* a, const Picture* b) { return a->time < b->time; });
    if (probes.count(prefix)) {
      g.probe = probes[prefix];
      g.grouped_by += fmt::format(", probe '{}_ball'", prefix);
    }
    out.push_back(std::move(g));
  }
  return out;
}

std::vector<ConditionGuess> by_sequence(std::vector<const Picture*> pics, bool single) {
  std::stable_sort(pics.begin(), pics.end(),
                   [](const Picture* a, const Picture* b) { return a->time < b->time; });
  std::vector<ConditionGuess> out;
  std::string why = "first picture";
  for (const Picture* p : pics) {
    bool start = out.empty();
    if (!start) {
      const ConditionGuess& g = out.back();
      const Picture* last = g.brackets.back();
      const bool exif_times = last->time_source == "EXIF" && p->time_source == "EXIF";
      if (single) {
        start = true, why = "one picture per condition";
      } else if (p->width != last->width || p->height != last->height) {
        start = true, why = "picture size changed";
      } else if (std::any_of(g.brackets.begin(), g.brackets.end(),
                             [&](const Picture* q) { return same_exposure(*p, *q); })) {
        start = true, why = "exposure time repeats";
      } else if (exif_times && p->time - last->time > 30.0) {
        start = true, why = fmt::format("{:.0f} s after the previous picture", p->time - last->time);
      }
    }
    if (start) {
      ConditionGuess g;
      g.id = fmt::format("condition_{}", out.size() + 1);
      g.grouped_by = "capture time and exposure (" + why + ")";
      out.push_back(std::move(g));
    }
    out.back().brackets.push_back(p);
  }
  // Named after the pictures' common prefix ("memorial", or "IMG_1", "IMG_2", ...).
  const std::string prefix = pics.empty() ? "" : id_of(name_prefix(pics.front()->name), 0);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i].id = out.size() == 1 ? prefix : fmt::format("{}_{}", prefix, i + 1);
  return out;
}

}  // namespace

std::string name_prefix(const std::string& name) {
  std::string stem = fs::path(name).stem().string();
  while (!stem.empty() && (std::isdigit(static_cast<unsigned char>(stem.back())) ||
                           is_sep(stem.back())))
    stem.pop_back();
  return stem.empty() ? fs::path(name).stem().string() : stem;
}

ShutterGuess shutter_of(const Picture& p) {
  if (p.exif.exposure_time)
    return {p.exif.exposure_time,
            p.format == "raw" ? "RAW metadata exposure time" : "EXIF exposure time"};
  if (p.listed_shutter) return {p.listed_shutter, p.listed_source};
  return {};
}

Grouping group_pictures(const std::vector<Picture>& pictures, CaptureKind kind) {
  Grouping g;
  std::vector<const Picture*> pics;
  for (const Picture& p : pictures) {
    if (is_mask(p)) {
      if (g.object_mask == nullptr) g.object_mask = &p;
      continue;
    }
    pics.push_back(&p);
  }
  if (kind == CaptureKind::light_stage) {
    LightStageGuess ls;
    ls.images = pics;
    std::stable_sort(ls.images.begin(), ls.images.end(), [](const Picture* a, const Picture* b) {
      return index_in_name(*a) < index_in_name(*b);
    });
    // prefix{i}suffix with consecutive, unpadded indices: a pattern; else the list.
    const std::string first = ls.images.empty() ? "" : ls.images.front()->name;
    const long i0 = ls.images.empty() ? -1 : index_in_name(*ls.images.front());
    const std::string stem = fs::path(first).stem().string();
    const std::string digits = std::to_string(i0);
    bool pattern = i0 >= 0 && stem.size() >= digits.size() &&
                   stem.compare(stem.size() - digits.size(), digits.size(), digits) == 0;
    const std::string head = pattern ? stem.substr(0, stem.size() - digits.size()) : "";
    const std::string tail = fs::path(first).extension().string();
    for (std::size_t k = 0; pattern && k < ls.images.size(); ++k)
      pattern = ls.images[k]->name == head + std::to_string(i0 + static_cast<long>(k)) + tail;
    if (pattern) {
      ls.pattern = head + "{i}" + tail;
      ls.start = static_cast<int>(i0);
    }
    ls.grouped_by = fmt::format("{} pictures in the order of the number in their names",
                                ls.images.size());
    g.light_stage = std::move(ls);
    return g;
  }
  std::map<std::string, int> prefixes;
  for (const Picture* p : pics) {
    std::string owner;
    const std::string prefix = name_prefix(p->name);
    if (!probe_owner(prefix, owner) || owner.empty()) ++prefixes[prefix];
  }
  if (prefixes.size() >= 2) {
    g.conditions = by_name(pics);
  } else {
    // One camera numbering (IMG_0001 ...): free form without repeated exposures is one
    // picture per condition; otherwise exposure sequences.
    bool bracketed = false;
    for (std::size_t i = 1; i < pics.size(); ++i)
      if (!same_exposure(*pics[i], *pics[0])) bracketed = true;
    g.conditions = by_sequence(pics, kind == CaptureKind::free_form && !bracketed);
  }
  return g;
}

}  // namespace relight::author
