// gear render: a flight log (gear fly's trajectory.csv) played back offscreen through
// EGL into PNG frames, an MP4 and a preview strip (reports/render.h), with render.json
// (what was rendered, how); --out is replaced all or nothing (reports/staged_dir.h).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <stdexcept>
#include <string>

#include "cli/commands.h"
#include "cli/text_file.h"
#include "harness/sequence_log.h"
#include "reports/render.h"
#include "reports/staged_dir.h"

namespace gear::cli {
namespace {

namespace fs = std::filesystem;

struct RenderArgs {
  std::string trajectory, out, size = "1280x720";
  double fps = 50, trail_s = 3.0;
  int strip = 6, repetition = 0;
  bool frames = false, no_frames = false, no_video = false, no_legend = false;
};

void run_render(const RenderArgs& a) {
  require_file("--trajectory", a.trajectory);
  reports::RenderOptions o;
  std::smatch m;
  static const std::regex size_re("^([0-9]{1,9})x([0-9]{1,9})$");
  if (!std::regex_match(a.size, m, size_re))
    throw std::invalid_argument("--size '" + a.size + "': expected WIDTHxHEIGHT, e.g. 1280x720");
  o.width = std::stoi(m[1]);
  o.height = std::stoi(m[2]);
  // checked here too (reports::check_options would refuse it) so that the message names the flag
  const auto side_ok = [](int px) { return px >= reports::kMinRenderSide && px <= reports::kMaxRenderSide; };
  if (!side_ok(o.width) || !side_ok(o.height))
    throw std::invalid_argument("--size '" + a.size + "': each side must be in [" +
                                std::to_string(reports::kMinRenderSide) + ", " +
                                std::to_string(reports::kMaxRenderSide) + "] pixels");
  o.fps = a.fps;
  o.trail_s = a.trail_s;
  o.strip_frames = a.strip;
  o.write_frames = a.frames && !a.no_frames;
  o.write_video = !a.no_video;
  o.legend = !a.no_legend;
  if (!o.write_frames && !o.write_video && o.strip_frames == 0)
    throw std::invalid_argument("--no-video with --strip 0 and without --frames writes nothing");

  reports::check_replaceable(a.out, "render.json", reports::kRenderFormat, "an earlier gear render output");
  reports::check_inputs_outside(a.out, {a.trajectory});
  const auto samples = harness::read_flight_csv(a.trajectory, a.repetition);
  // rendered into a stage, which then replaces --out (reports/staged_dir.h); the summary's
  // paths are made to name the final directory
  reports::RenderSummary s;
  nlohmann::json j;
  const fs::path final_dir = reports::normalised_dir(a.out);
  reports::write_staged(a.out, [&](const fs::path& stage) {
    try {
      s = reports::render_flight(samples, o, stage.string());
    } catch (const std::runtime_error& e) {  // what it rendered from, named
      throw std::runtime_error("rendering " + a.trajectory + ": " + e.what());
    }
    for (std::string* p : {&s.video_path, &s.frames_dir, &s.strip_path})
      if (!p->empty()) *p = (final_dir / fs::path(*p).lexically_relative(stage)).string();
    j = {{"format", reports::kRenderFormat},
         {"trajectory", a.trajectory},
         {"repetition", a.repetition},
         {"frames", s.frames},
         {"flight_s", s.flight_s},
         {"fps", o.fps},
         {"width", o.width},
         {"height", o.height},
         {"video", s.video_path},
         {"codec", s.codec},
         {"codec_note", s.codec_note},
         {"video_frames_read", s.video_frames_read},
         {"strip", s.strip_path},
         {"renderer", s.renderer},
         {"wall_s", s.wall_s},
         {"git_rev", git_rev()}};
    std::ofstream(stage / "render.json") << j.dump(2) << "\n";
  });
  std::printf("rendered %d frames (%.2f s of flight at %.0f fps, %dx%d) in %.1f s with %s\n",
              s.frames, s.flight_s, o.fps, o.width, o.height, s.wall_s, s.renderer.c_str());
  if (!s.video_path.empty())
    std::printf("video: %s (%s, %d frames decoded back)\n", s.video_path.c_str(), s.codec.c_str(),
                s.video_frames_read);
  if (!s.codec_note.empty()) std::printf("note: %s\n", s.codec_note.c_str());
  if (!s.frames_dir.empty()) std::printf("frames: %s\n", s.frames_dir.c_str());
  if (!s.strip_path.empty()) std::printf("strip: %s\n", s.strip_path.c_str());
  std::cout << j.dump() << std::endl;
}

}  // namespace

void add_render(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand(
      "render", "play a flight log back as an MP4 (H.264) and a strip (offscreen OpenGL through EGL)");
  cmd->add_option("--trajectory", args->trajectory, "flight log CSV written by 'gear fly'")
      ->required();
  cmd->add_option("--out", args->out, "output directory")->required()->check(kNonEmpty);
  cmd->add_option("--repetition", args->repetition, "which recorded repetition of the flight log")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--fps", args->fps, "frames per second of flight time")->capture_default_str()->check(CLI::Range(1.0, 240.0));
  cmd->add_option("--size", args->size, "frame size WIDTHxHEIGHT (even)")->capture_default_str();
  cmd->add_option("--trail", args->trail_s, "trail fade time (s)")->capture_default_str()->check(CLI::Range(0.01, 600.0));
  cmd->add_option("--strip", args->strip, "frames in the preview strip (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 24));
  cmd->add_flag("--frames", args->frames, "also write every frame as DIR/frames/frame_NNNNN.png");
  cmd->add_flag("--no-frames", args->no_frames, "no PNG frames (the default; overrides --frames)");
  cmd->add_flag("--no-legend", args->no_legend, "no legend of trail colours and markers");
  cmd->add_flag("--no-video", args->no_video, "skip the MP4");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace gear::cli
