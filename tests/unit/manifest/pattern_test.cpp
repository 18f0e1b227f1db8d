// GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s <regex> with sanitizers (a false
// positive in the library); this test compares against std::regex on purpose.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// The linear pattern matcher that replaced std::regex for the schemas' "pattern"s: it agrees
// with std::regex_search on every pattern the schemas use (random short texts from the
// patterns' own alphabet), handles 1,000,000 characters (std::regex crashed on 40,000 with a
// stack overflow), and refuses what it cannot handle instead of ignoring it.
#include "manifest/pattern.h"

#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using relight::manifest::detail::Pattern;

namespace {

fs::path repo() { return fs::path(RELIGHT_TEST_DATA).parent_path().parent_path(); }

void collect_patterns(const nlohmann::json& j, std::set<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (k == "pattern" && v.is_string()) out.insert(v.get<std::string>());
      collect_patterns(v, out);
    }
  } else if (j.is_array()) {
    for (const auto& v : j) collect_patterns(v, out);
  }
}

std::set<std::string> schema_patterns() {
  std::set<std::string> out;
  for (const char* name : {"capture", "pipeline", "scene"}) {
    std::ifstream in(repo() / "schemas" / (std::string(name) + ".schema.json"));
    REQUIRE(in);
    collect_patterns(nlohmann::json::parse(in), out);
  }
  return out;
}

}  // namespace

TEST_CASE("the linear matcher agrees with std::regex_search on every schema pattern") {
  std::set<std::string> patterns = schema_patterns();
  REQUIRE(patterns.size() >= 4);
  patterns.insert("^(ab|a)*c?$");
  patterns.insert("x[^0-9]+y|^z");
  std::mt19937 rng(17);
  const std::string alphabet = "0123456789./\"sfF+-_aAbz{}iy ";
  std::size_t tried = 0, matched = 0;
  for (const auto& p : patterns) {
    Pattern mine(p);
    std::regex theirs(p, std::regex::ECMAScript);
    for (int k = 0; k < 4000; ++k) {
      std::string t;
      std::size_t n = rng() % 9;
      for (std::size_t i = 0; i < n; ++i) t += alphabet[rng() % alphabet.size()];
      bool want = std::regex_search(t, theirs);
      CHECK_MESSAGE(mine.search(t) == want, "pattern " << p << " on '" << t << "'");
      ++tried;
      matched += want ? 1 : 0;
    }
  }
  // The texts exercise both outcomes (a test that only sees "no match" proves little).
  CHECK(matched > tried / 50);
  for (const char* t : {"1/60", "0.5", "2s", "1.3\"", "1/0", "0/1", "0", "00.0s"}) {
    bool want = std::regex_search(std::string(t), std::regex(*patterns.begin()));
    CHECK(Pattern(*patterns.begin()).search(t) == want);
  }
}

TEST_CASE("the linear matcher takes a million characters in linear time, without recursion") {
  for (const auto& p : schema_patterns()) {
    Pattern mine(p);
    std::string ok(1000000, '1');
    std::string bad = ok + "#";
    auto t0 = std::chrono::steady_clock::now();
    mine.search(ok);
    CHECK_FALSE(Pattern("^[A-Za-z0-9_.-]+$").search(bad));
    CHECK(Pattern("^[A-Za-z0-9_.-]+$").search(ok));
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK_MESSAGE(s < 5.0, p << " took " << s << " s");
  }
}

TEST_CASE("the linear matcher refuses constructs it does not implement") {
  for (const char* p : {"a{2}", "a*?", "(?<=a)b", "\\1", "(a", "a)", "[a", "*a", "\\bx"}) {
    CHECK_THROWS_AS(Pattern{p}, std::logic_error);
  }
  CHECK(Pattern("\\{i\\}").search("img_{i}.png"));
  CHECK_FALSE(Pattern("\\{i\\}").search("img_i.png"));
}
