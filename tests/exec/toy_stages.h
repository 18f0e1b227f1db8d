#pragma once
/// Toy stages for executor tests (header-only so unit tests and relight-testexec share them).
/// Each is a pure function of its input files and params, writing text files:
///   constant  params.text -> first output
///   concat    every input file of every slot, in order, joined by params.sep (default "")
///   upper     slot "in" upper-cased
///   length    decimal byte count of slot "in" (lets tests change bytes but not the output)
///   sleep     sleeps params.ms (reporting progress), then copies slot "in" or params.text
///   fail      throws UserError(params.message)
///   split     one file per line of slot "in" into the folder output ("lines/0.txt", ...)
#include <atomic>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include "base/error.h"
#include "base/files.h"
#include "core/executor.h"

namespace relight::testexec {

/// Runs toy stages; counts how often each node id ran (thread-safe).
class ToyRunner : public core::NodeRunner {
 public:
  void run(const core::Node& node, const core::NodeJob& job) override {
    {
      std::lock_guard<std::mutex> g(mutex_);
      ++runs_[node.id];
    }
    auto param = [&](const char* key, const std::string& fallback) {
      return node.params.contains(key) ? node.params.at(key).get<std::string>() : fallback;
    };
    auto input = [&](const std::string& slot) {
      auto it = job.inputs.find(slot);
      if (it == job.inputs.end() || it->second.size() != 1)
        fail("{}: expects exactly one file in slot '{}'", node.kind, slot);
      return read_file_text(it->second.front());
    };
    auto out = [&](std::size_t i) {
      if (node.outputs.size() <= i) fail("{}: expects an output #{}", node.kind, i + 1);
      std::string name = node.outputs[i];
      if (!name.empty() && name.back() == '/') name.pop_back();
      return job.output_dir / name;
    };
    auto write = [](const std::filesystem::path& p, const std::string& text) {
      std::ofstream f(p, std::ios::binary);
      f << text;
      if (!f) fail("{}: cannot write", p.string());
    };
    const std::string& kind = node.kind;
    if (kind == "constant") {
      write(out(0), param("text", ""));
    } else if (kind == "concat") {
      std::string text, sep = param("sep", "");
      bool first = true;
      for (const auto& slot : node.inputs)
        for (const auto& p : job.inputs.at(slot.name)) {
          if (!first) text += sep;
          text += read_file_text(p);
          first = false;
        }
      write(out(0), text);
    } else if (kind == "upper") {
      std::string text = input("in");
      for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      write(out(0), text);
    } else if (kind == "length") {
      write(out(0), std::to_string(input("in").size()) + "\n");
    } else if (kind == "sleep") {
      const int ms = node.params.value("ms", 100);
      for (int k = 0; k < 10; ++k) {
        job.progress(k / 10.0, "step " + std::to_string(k + 1) + "/10");
        std::this_thread::sleep_for(std::chrono::milliseconds(ms / 10));
      }
      write(out(0), job.inputs.count("in") ? input("in") : param("text", ""));
    } else if (kind == "fail") {
      fail("{}", param("message", "the toy stage failed on purpose"));
    } else if (kind == "split") {
      std::filesystem::create_directories(out(0));
      std::istringstream lines(input("in"));
      std::string line;
      for (int k = 0; std::getline(lines, line); ++k)
        write(out(0) / (std::to_string(k) + ".txt"), line + "\n");
    } else {
      fail("unknown toy stage kind '{}'", kind);
    }
  }

  /// How many times node `id` ran.
  int runs(const std::string& id) const {
    std::lock_guard<std::mutex> g(mutex_);
    auto it = runs_.find(id);
    return it == runs_.end() ? 0 : it->second;
  }
  /// Total runs of all nodes.
  int total_runs() const {
    std::lock_guard<std::mutex> g(mutex_);
    int n = 0;
    for (const auto& [id, k] : runs_) n += k;
    return n;
  }
  void reset() {
    std::lock_guard<std::mutex> g(mutex_);
    runs_.clear();
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, int> runs_;
};

}  // namespace relight::testexec
