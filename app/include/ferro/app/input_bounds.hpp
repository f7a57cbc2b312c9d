#pragma once
// Bounds on what the command line and the scenario files may ask of a run (docs/inputs.md
// lists every one with its refusal). Each is checked before any work or file that grows with
// it, so that a small input can neither exhaust the machine nor run for hours.

#include <cstddef>
#include <cstdint>

namespace ferro::app::bounds {

/// Largest seed (plant, probe, emulator): seeds are signed 32-bit in the files so that they
/// read the same in every tool that opens them (Python, spreadsheets).
constexpr std::uint64_t kMaxSeed = 2147483647;

/// Most control cycles of one run: 10 000 s at the paper's 20 ms, ≈ 3 hours. The run's metrics
/// keep ten numbers per cycle (≈ 40 MB at this bound).
constexpr long kMaxRunCycles = 500000;

/// Largest run log `ferro identify` reads: the longest run's rows at 512 bytes each, twice
/// what a row of log.csv takes.
constexpr std::size_t kMaxLogFileBytes = static_cast<std::size_t>(kMaxRunCycles) * 512;

/// Longest scenario name, which names the run's folders.
constexpr std::size_t kMaxNameLength = 64;

/// Most runs of one study (scenarios × controllers × seeds), each a folder and a process: the
/// full study is 108; 10 000 runs of the shortest scenario take a day on 2 cores.
constexpr long kMaxStudyRuns = 10000;
/// Most runs at a time: more than the cores only queues them in the kernel.
constexpr int kMaxStudyJobs = 256;

/// Most probe positions of `ferro measure-field` (five readings each): a 1 mm grid over the
/// paper's 10 cm × 10 cm is 10 201.
constexpr long kMaxProbePositions = 40000;
/// Most pattern images a camera registration reads: OpenCV's guide wants 10–20; each is held
/// decoded (up to kMaxCameraPixels) until the fit is done.
constexpr std::size_t kMaxRegistrationImages = 100;

/// `ferro track` fails when more than this fraction of the container's frames could not be
/// decoded: a few damaged frames are a recording's, more are a damaged file.
constexpr double kMaxLostFrameFraction = 0.01;
/// `ferro track` fails when the tracker lost the droplet in more than this fraction of the
/// frames: a ball passing over it or a glare hides it for a few frames, damaged or foreign
/// frames hide it for many.
constexpr double kMaxTrackerLostFraction = 0.1;

}  // namespace ferro::app::bounds
