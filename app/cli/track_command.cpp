// ferro track VIDEO --out TRACKS.csv: the tracker over a recorded video (design §8).

#include <memory>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "ferro/app/track_video.hpp"

namespace ferro::cli {

Command addTrackCommand(CLI::App& app) {
  auto options = std::make_shared<app::TrackOptions>();
  CLI::App* track = app.add_subcommand("track", "Run the tracker over a recorded video; writes TRACKS.csv");
  track->add_option("video", options->video, "Video file, device number or capture pipeline")->required();
  track->add_option("--out", options->out, "Output CSV (frame, t_s, droplet_x_mm, ..., lost)")->required();
  track->add_option("--rig", options->rig, "Rig file or built-in rig name (camera model, blob sizes)");
  return {track, [options] {
            const app::TrackOutcome outcome = app::trackVideo(*options);
            fmt::print("tracked {} frames of {} (its container announces {}), the droplet lost in {}; wrote {}\n",
                       outcome.frames, options->video, outcome.announced, outcome.lost, options->out);
            return kExitOk;
          }};
}

}  // namespace ferro::cli
