// `gear render`: a flight log played back as PNG frames, an MP4 (OpenCV, 'mp4v') and a
// preview strip of a few frames side by side. The camera follows the drone: it looks at
// a low-passed drone position, clamped so that the drone stays near the image centre,
// from the side of the trajectory's main horizontal direction.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "harness/sequence_log.h"
#include "reports/render_scene.h"

namespace gear::reports {

// the most frames one render writes (30 min of flight at 50 fps): a longer flight log is
// refused before anything is written
inline constexpr long long kMaxRenderFrames = 90000;
// pixels per side of a frame: [kMinRenderSide, kMaxRenderSide] (8K at most)
inline constexpr int kMinRenderSide = 16, kMaxRenderSide = 7680;

struct RenderOptions {
  int width = 1280, height = 720;  // pixels
  double fps = 50;                 // frames per second of flight time
  double trail_s = 3.0;            // trail fade time (s)
  bool write_frames = false;       // DIR/frames/frame_NNNNN.png (on request: large)
  bool write_video = true;         // DIR/flight.mp4 (verified by reading it back): H.264
                                   // ('avc1' through OpenCV's FFmpeg backend), else 'mp4v'
  bool legend = true;              // HUD legend: trail colours by step, command markers
  int strip_frames = 6;            // DIR/strip.png: this many frames side by side, 0: none
  int strip_height = 225;          // pixels of each strip tile
  DroneLook look;
  // camera; NaN / 0: chosen from the trajectory
  double cam_azimuth_rad = std::numeric_limits<double>::quiet_NaN();  // view direction yaw
  double cam_elevation_rad = 0.18;                                    // above the horizon
  double cam_distance_m = 0;                                          // eye to target
  double cam_follow_tau_s = 0.4;  // low-pass of the look-at point (s)
};

struct RenderSummary {
  int frames = 0;
  std::string frames_dir;     // empty when frames were not written
  std::string video_path;     // empty when no video was written
  std::string codec;          // "avc1" (H.264) or "mp4v" (MPEG-4 Part 2, the fallback)
  std::string codec_note;     // why the fallback was taken; empty for H.264
  int video_frames_read = 0;  // frames decoded back from the MP4
  std::string strip_path;
  std::string renderer;  // GL version / renderer string
  double flight_s = 0;   // flight time covered
  double wall_s = 0;
};

// the primitive and its command as the HUD and legend show them ("flip w = 5.0 rad/s":
// Hershey fonts have no Greek letters, so they are spelled), and the HUD's top line
std::string command_text(const harness::Command& c);
std::string hud_text(double t, int step, const harness::Command& cmd);

// throws RenderError (no EGL display, unwritable output, video not readable) before
// writing anything where it can: the context opens first
RenderSummary render_flight(const std::vector<harness::FlightSample>& samples,
                            const RenderOptions& options, const std::string& out_dir);

// the camera render_flight uses at time t (exposed for tests and the plots)
class FollowCamera {
 public:
  FollowCamera(const std::vector<harness::FlightSample>& samples, const RenderOptions& o);
  // advance to time t with the drone at p_w; dt ≤ 0 snaps to it
  Camera update(const Eigen::Vector3d& p_w, double dt_s);

 private:
  Eigen::Vector3d dir_w_;  // unit vector from target to eye
  double distance_m_, tau_s_, fov_y_rad_;
  Eigen::Vector3d target_w_;
  bool started_ = false;
};

}  // namespace gear::reports
