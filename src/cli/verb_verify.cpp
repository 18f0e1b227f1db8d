// `relight-pipeline verify [--cache DIR]`: checks that every cache object still hashes to its
// name, evicts the damaged ones (their nodes run again next time) and prints a summary line.
#include "cli/verb_verify.h"

#include <cstdio>
#include <memory>
#include <string>

#include "cli/cache_options.h"
#include "cli/runner.h"
#include "core/verify.h"

namespace relight::cli {

void add_verify_verb(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CacheOptions>();
  CLI::App* verb = app.add_subcommand(
      "verify",
      "Check the cache: rehash every object, evict those whose bytes no longer match their "
      "hash (the node that made one runs again next time) and print 'verify: N objects "
      "checked (B MB), D damaged, E evicted'. Exit 1 when something was damaged.");
  add_cache_options(*verb, *o);
  verb->callback([o, &exit_code] {
    const std::filesystem::path dir = o->dir();
    const core::VerifyReport r = core::verify_and_evict(dir, o->lock_timeout);
    for (const auto& w : r.warnings) std::printf("warning: %s\n", w.c_str());
    std::printf("%s\n", r.summary_line().c_str());
    std::fflush(stdout);
    exit_code = r.damaged == 0 ? 0 : 1;
  });
}

}  // namespace relight::cli
