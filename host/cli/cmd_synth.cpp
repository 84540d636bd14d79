// `uniplane synth --out DIR --scenes N --seed S`: procedural indoor scenes with exact plane ground
// truth, each rendered on the GPU into the ScanNet layout (see host/synth/scene_writer.h), with progress
// (frames, ms per frame, ETA) and optionally a contact sheet (RGB, depth, plane ids) of the first scene.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "host/cli/commands.h"
#include "host/synth/contact_sheet.h"
#include "host/synth/scene_writer.h"
#include "host/synth/textures.h"

namespace uniplane::cli {

namespace {

struct SynthArgs {
  std::string out, contact_sheet;
  int scenes = 1;
  uint64_t seed = 0;
  int samples = 4;
  bool no_shadows = false, no_photos = false;
  std::vector<std::string> photo_dirs;
  host::synth::SynthWriteOptions write;
};

std::string duration(double s) {
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof(buf), "%.0fs", s);
  else
    std::snprintf(buf, sizeof(buf), "%dm%02ds", int(s) / 60, int(s) % 60);
  return buf;
}

}  // namespace

void add_synth_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand(
      "synth",
      "Generate procedural indoor scenes with exact plane ground truth, rendered on the GPU, in the "
      "ScanNet layout plus planes.json, planes_mesh.ply (the observed surfaces) and plane_id/<i>.png");
  auto a = std::make_shared<SynthArgs>();
  cmd->add_option("--out", a->out, "Output folder; scene i goes to OUT/synth_s<seed>_<iii>")->required();
  cmd->add_option("--scenes", a->scenes, "Number of scenes")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", a->seed, "Seed: the same seed gives the same bytes")->capture_default_str();
  cmd->add_option("--frames", a->write.frames, "Frames per scene (30 fps)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--width", a->write.width, "Image width")
      ->capture_default_str()
      ->check(CLI::Range(8, 8192));
  cmd->add_option("--height", a->write.height, "Image height")
      ->capture_default_str()
      ->check(CLI::Range(8, 8192));
  cmd->add_option("--samples", a->samples, "Colour rays per pixel: 4 (supersampled) or 1")
      ->capture_default_str()
      ->check(CLI::IsMember({1, 4}));
  cmd->add_flag("--no-shadows", a->no_shadows, "No shadow rays (faster)");
  cmd->add_flag("--no-photos", a->no_photos,
                "Procedural textures only (no photographs from Debian packages)");
  cmd->add_option("--photo-dir", a->photo_dirs,
                  "Folders of photographs for textures (default: the Debian ones)");
  cmd->add_flag("--overwrite", a->write.overwrite, "Replace existing scene folders");
  cmd->add_option("--contact-sheet", a->contact_sheet, "Also write a PNG contact sheet of the first scene");
  cmd->callback([a, &g] {
    a->write.render.color_samples = a->samples;
    a->write.render.shadows = !a->no_shadows;
    if (!a->no_photos) {
      const auto dirs = a->photo_dirs.empty() ? host::synth::default_photo_dirs() : a->photo_dirs;
      a->write.scene.photos = host::synth::find_photos(dirs);
    }
    std::cerr << "uniplane synth: " << a->scenes << " scene(s) of " << a->write.frames << " frames at "
              << a->write.width << "x" << a->write.height << ", " << a->write.scene.photos.size()
              << " photographs for textures\n";
    vk::Context ctx(context_options(g));
    const auto start = std::chrono::steady_clock::now();
    const long total_frames = long(a->scenes) * a->write.frames;
    std::string first_dir;
    for (int i = 0; i < a->scenes; ++i) {
      const uint64_t seed = host::synth::scene_seed(a->seed, i);
      char name[64];
      std::snprintf(name, sizeof(name), "synth_s%llu_%03d", static_cast<unsigned long long>(a->seed), i);
      const std::string dir = (std::filesystem::path(a->out) / name).string();
      if (i == 0) first_dir = dir;
      auto last_print = std::chrono::steady_clock::now() - std::chrono::hours(1);
      const auto progress = [&](int done, int total, double ms) {
        const auto now = std::chrono::steady_clock::now();
        if (done != total && now - last_print < std::chrono::seconds(2)) return;
        last_print = now;
        const double elapsed = std::chrono::duration<double>(now - start).count();
        const long finished = long(i) * a->write.frames + done;
        const double eta = elapsed / double(finished) * double(total_frames - finished);
        std::cerr << "  scene " << i + 1 << "/" << a->scenes << ": frame " << done << "/" << total << ", "
                  << int(ms + 0.5) << " ms/frame render, ETA " << duration(eta) << "\n";
      };
      const auto r = host::synth::write_synth_scene(ctx, dir, seed, a->write, progress);
      std::cout << r.dir << ": " << r.frames << " frames, " << r.planes_listed << " planes ("
                << r.planes_generated << " generated, " << int(100 * r.observed_fraction + 0.5)
                << "% of their surface observed), " << int(r.render_ms_per_frame + 0.5)
                << " ms/frame render, " << duration(r.total_s) << " total\n";
    }
    if (!a->contact_sheet.empty()) {
      host::synth::write_contact_sheet(first_dir, a->contact_sheet);
      std::cout << "contact sheet: " << a->contact_sheet << "\n";
    }
    finish_profile(ctx, g);
  });
}

}  // namespace uniplane::cli
