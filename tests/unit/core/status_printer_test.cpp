#include "core/status_printer.h"

#include <doctest/doctest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "executor_fixture.h"

using relight::core::StatusPrinter;

namespace {
using relight::core::test::Fixture;
std::string slurp(std::FILE* f) { return Fixture::slurp(f); }
}  // namespace

TEST_CASE("status printer: plain lines count finished nodes out of those left to run") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  StatusPrinter p(f, false, 4);
  p.node_cached();
  p.node_started("hdr/c1", "hdr_merge");
  p.node_progress("hdr/c1", 0.5, "half");  // too early to report
  p.node_finished("hdr/c1", "hdr_merge", 0.84);
  p.node_started("probe/c1", "probe_unwrap");
  p.node_failed("probe/c1", "probe_unwrap", "captures/egg.yaml:14:7", "ball circle outside image",
                0.07);
  p.node_skipped();
  p.line("ran 2 of 4 nodes (1 cached) in 0.9 s");
  CHECK(slurp(f) ==
        "[1/3] hdr_merge hdr/c1 0.8s\n"
        "[2/3] probe_unwrap probe/c1 0.1s\n"
        "FAILED: probe_unwrap probe/c1 (captures/egg.yaml:14:7)\n"
        "ball circle outside image\n"
        "ran 2 of 4 nodes (1 cached) in 0.9 s\n");
}

TEST_CASE("status printer: a terminal gets a redrawn progress bar for long nodes") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  StatusPrinter p(f, true, 2);
  p.node_started("relight/grace", "relight");
  std::this_thread::sleep_for(std::chrono::milliseconds(550));
  p.node_progress("relight/grace", 0.5, "frame 180/360");
  p.node_finished("relight/grace", "relight", 0.6);
  const std::string out = slurp(f);
  CHECK(out.find("[0/2] relight relight/grace [############............]  50% frame 180/360") !=
        std::string::npos);
  CHECK(out.find("\r\x1b[K[1/2] relight relight/grace 0.6s\n") != std::string::npos);
}
