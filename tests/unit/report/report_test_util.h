#pragma once
// Helpers shared by the report tests: a scratch folder per test, a test picture, graph nodes.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "core/graph.h"
#include "report/encode.h"

namespace relight::report::test {

/// A fresh folder under the system temp dir, removed on destruction.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() / ("relight-report-test-" + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

/// A w x h picture whose every byte differs from its neighbours'.
inline Rgb8 pattern(int w, int h) {
  Rgb8 im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        im.px(x, y)[c] = static_cast<std::uint8_t>((x * 7 + y * 13 + c * 101) % 256);
  return im;
}

/// A graph node of version 1 (for graphs made by hand).
inline core::Node make_node(std::string id, std::string kind, std::vector<core::InputSlot> in,
                            std::vector<std::string> outs) {
  core::Node n;
  n.id = std::move(id);
  n.kind = std::move(kind);
  n.version = 1;
  n.inputs = std::move(in);
  n.outputs = std::move(outs);
  return n;
}

}  // namespace relight::report::test
