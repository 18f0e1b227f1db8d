// `relight-pipeline edit CAPTURE.yaml`: writes the self-contained mask and light editor page
// (src/edit) and opens it in a browser when there is a display, else prints where it is.
#include <spawn.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "cli/app.h"
#include "edit/edit_page.h"

extern char** environ;

namespace relight::cli {

namespace {

namespace fs = std::filesystem;

// `NAME.edit.html` in the current folder, NAME the capture's file stem made file-safe.
fs::path default_out(const fs::path& capture) {
  std::string stem = capture.stem().string();
  for (char& ch : stem)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
      ch = '_';
  return fs::path((stem.empty() ? std::string("capture") : stem) + ".edit.html");
}

bool has_display() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (w && *w);
}

// Starts `xdg-open page` and does not wait (some desktops keep it until the browser exits);
// false when it cannot start (no xdg-open).
bool open_in_browser(const fs::path& page) {
  std::string file = fs::absolute(page).string();
  char prog[] = "xdg-open";
  char* argv[] = {prog, file.data(), nullptr};
  pid_t pid = 0;
  return posix_spawnp(&pid, prog, nullptr, nullptr, argv, environ) == 0;
}

}  // namespace

void add_edit_verb(CLI::App& app, int& exit_code) {
  struct Options {
    std::string capture, out;
    int width = 0;
    bool no_open = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "edit",
      "Write a self-contained HTML page (no server) to paint and erase each condition's masks "
      "on its unwrapped probe, add, move and delete light points and rectangles and set roles, "
      "then export the capture manifest and the mask PNGs. Opens it when a display is there.");
  verb->add_option("capture", o->capture, "Capture manifest (office room or free form)")
      ->required();
  verb->add_option("--out", o->out, "Page to write (default: ./<capture stem>.edit.html)");
  verb->add_option("--width", o->width,
                   "Lat-long grid width when the capture has no masks (default 128; with masks "
                   "the grid is their size)");
  verb->add_flag("--no-open", o->no_open, "Only write the page, do not open a browser");
  verb->callback([o, &exit_code] {
    const fs::path capture = o->capture;
    const fs::path out = o->out.empty() ? default_out(capture) : fs::path(o->out);
    edit::EditPageOptions options;
    options.width = o->width;
    const edit::EditPage page = edit::make_edit_page(capture, options);
    if (!out.parent_path().empty()) {
      std::error_code ec;
      fs::create_directories(out.parent_path(), ec);
    }
    write_file_atomic(out, page.html);
    std::printf(
        "edit: wrote %s (%.0f KB): %d conditions (%d with a probe), %d masks, lat-long grid "
        "%dx%d\n",
        out.string().c_str(), page.html.size() / 1024.0, page.conditions, page.probes, page.masks,
        page.width, page.height);
    if (!o->no_open && has_display() && open_in_browser(out))
      std::printf("edit: opening it with xdg-open: file://%s\n",
                  fs::absolute(out).string().c_str());
    else
      std::printf("edit: open it in a browser: file://%s\n", fs::absolute(out).string().c_str());
    std::fflush(stdout);
    exit_code = 0;
  });
}

}  // namespace relight::cli
