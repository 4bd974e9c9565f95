// All-or-nothing output directories: everything is written into a staging directory
// beside DIR, which then replaces DIR by rename (the previous DIR is moved aside first and
// restored if the second rename fails). A failure while writing leaves DIR as it was:
// absent, or the previous good results. Used by every command that writes a directory
// of results (eval reports, gear fly, gear render).
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace gear::reports {

// dir as an absolute, normal path without a trailing separator ("out/" -> /abs/out)
std::filesystem::path normalised_dir(const std::string& dir);

// dir as shown in a message: at most 80 characters (the middle of a longer path elided)
std::string shown_path(const std::string& path);

// Refuses (std::runtime_error naming dir) an output path no command may write: empty, too
// long a path or folder name, the working directory or a folder above it, a parent that is
// a file, or a place where folders cannot be created (/proc, a read-only mount). Call
// before the work.
void check_out_path(const std::string& dir);

// Refuses (std::runtime_error naming dir) an output directory that write_staged must not
// replace: a file, a path under a file, the working directory or a folder above it, or a
// non-empty directory whose `marker` (a JSON file every earlier output of this kind holds)
// is missing or does not say "format": `format` (a folder of someone else's that happens to
// hold a results.json is not ours to wipe); `what` names that kind in the message. Call
// before the work, so a bad --out fails in seconds.
void check_replaceable(const std::string& dir, const std::string& marker, const std::string& format,
                       const std::string& what);

// Refuses (std::runtime_error naming both) an output directory that holds one of the
// command's input files: replacing the directory would delete the input. Call before the
// work, with every file the command reads (non-files, e.g. "geometric", are skipped).
void check_inputs_outside(const std::string& dir, const std::vector<std::string>& inputs);

// the "format" of each kind of output directory's marker file
inline constexpr const char* kResultsFormat = "gear-results";      // results.json (eval reports)
inline constexpr const char* kFlyFormat = "gear-fly-outcome";      // outcome.json (gear fly)
inline constexpr const char* kRenderFormat = "gear-render";        // render.json (gear render)

// fill(stage) writes the directory's files into stage; then stage becomes dir.
// Exceptions from fill propagate, after the stage is removed.
void write_staged(const std::string& dir, const std::function<void(const std::filesystem::path& stage)>& fill);

}  // namespace gear::reports
