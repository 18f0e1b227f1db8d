// The manifest corpus: every broken manifest under tests/manifests/invalid/ gives exactly the
// messages of the .expected file beside it; every manifest under tests/manifests/valid/ and the
// sample capture validate cleanly.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "base/files.h"
#include "manifest/validate.h"

namespace fs = std::filesystem;
using relight::manifest::ManifestKind;
using relight::manifest::Problems;
using relight::manifest::validate_manifest;

namespace {

fs::path corpus_dir() { return fs::path(RELIGHT_TEST_DATA).parent_path() / "manifests"; }

std::vector<fs::path> yaml_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// The report with the corpus folder taken out of every path, so the text reads as if the
// validator ran inside the folder (which is what the .expected files show).
std::string report_in(const fs::path& dir, const fs::path& file) {
  Problems problems;
  validate_manifest(file, problems);
  std::string text = problems.str();
  const std::string prefix = dir.string() + "/";
  for (auto pos = text.find(prefix); pos != std::string::npos; pos = text.find(prefix, pos))
    text.erase(pos, prefix.size());
  return text;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

TEST_CASE("every broken manifest gives exactly its expected messages") {
  const fs::path dir = corpus_dir() / "invalid";
  auto files = yaml_files(dir);
  CHECK(files.size() >= 30);
  for (const auto& file : files) {
    fs::path expected = file;
    expected.replace_extension(".expected");
    INFO("manifest: " << file.filename().string());
    REQUIRE(fs::exists(expected));
    std::string want = trimmed(relight::read_file_text(expected));
    std::string got = report_in(dir, file);
    // The io library's own wording for a non-image is its business: the .expected file
    // pins our part of the message and IOMSG stands for io's text.
    if (auto at = want.find("IOMSG"); at != std::string::npos) {
      REQUIRE(got.size() >= at);
      CHECK(got.substr(0, at) == want.substr(0, at));
      CHECK(got.find("not_an_image.png") != std::string::npos);
    } else {
      CHECK(got == want);
    }
  }
}

TEST_CASE("valid manifests and the sample capture validate cleanly") {
  const fs::path dir = corpus_dir() / "valid";
  auto files = yaml_files(dir);
  files.push_back(corpus_dir().parent_path().parent_path() / "captures" / "sample" /
                  "capture.yaml");
  CHECK(files.size() >= 5);
  for (const auto& file : files) {
    INFO("manifest: " << file.string());
    Problems problems;
    ManifestKind kind = validate_manifest(file, problems);
    CHECK(problems.str() == "");
    CHECK(kind != ManifestKind::unknown);
  }
}
