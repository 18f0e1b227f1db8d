// `relight-pipeline init DIR`: a commented capture manifest from a folder of photographs
// (src/author): pictures grouped into conditions and brackets, exposures from EXIF, mirror
// balls found, every guess marked and every undecided value a TODO that `validate` reports.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "author/capture_writer.h"
#include "author/group.h"
#include "author/scan.h"
#include "base/error.h"
#include "base/files.h"
#include "cli/app.h"

namespace relight::cli {

void add_init_verb(CLI::App& app, int& exit_code) {
  struct Options {
    std::string dir, kind = "office_room", out;
    bool force = false, no_ball = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "init",
      "Write a capture manifest from a folder of photographs (JPEG, PNG, TIFF, EXR, RAW): groups "
      "them into conditions and brackets, fills exposures from EXIF, finds each mirror ball, marks "
      "every guess with '# found:' and leaves a TODO that validate reports for anything "
      "undecided. The decisions are printed as a table.");
  verb->add_option("dir", o->dir, "Folder of photographs")->required();
  verb->add_option("--kind", o->kind, "office_room, free_form or light_stage")
      ->check(CLI::IsMember({"office_room", "free_form", "light_stage"}))
      ->capture_default_str();
  verb->add_option("--out", o->out, "Manifest to write (default: DIR/capture.yaml)");
  verb->add_flag("--force", o->force, "Replace an existing manifest");
  verb->add_flag("--no-ball", o->no_ball, "Do not look for mirror balls (circles stay TODO)");
  verb->callback([o, &exit_code] {
    namespace fs = std::filesystem;
    const fs::path dir = o->dir;
    const fs::path out = o->out.empty() ? dir / "capture.yaml" : fs::path(o->out);
    if (fs::exists(out) && !o->force)
      fail("{}: exists; pass --force to replace it, or --out another file", out.string());
    author::InitOptions io;
    io.kind = o->kind == "light_stage" ? author::CaptureKind::light_stage
              : o->kind == "free_form" ? author::CaptureKind::free_form
                                       : author::CaptureKind::office_room;
    io.dir = dir;
    io.manifest = out;
    io.find_balls = !o->no_ball;
    std::vector<std::string> warnings;
    const std::vector<author::Picture> pictures = author::scan_folder(dir, warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    const author::Grouping g = author::group_pictures(pictures, io.kind);
    const author::InitResult r = author::write_init_manifest(g, io);
    write_file_atomic(out, r.yaml);
    std::printf("%s", author::decision_table(r.decisions).c_str());
    if (r.todos > 0)
      std::printf("wrote %s: %d TODO value%s to fill in (relight-pipeline validate %s lists them)\n",
                  out.string().c_str(), r.todos, r.todos == 1 ? "" : "s", out.string().c_str());
    else
      std::printf("wrote %s: nothing left to fill in; check the '# found:' guesses\n",
                  out.string().c_str());
    std::fflush(stdout);
    exit_code = 0;
  });
}

}  // namespace relight::cli
