#pragma once
// Bounds on what an input file may ask of the model (docs/inputs.md lists every one with its
// refusal). Each is checked before any work that grows with it, so that a small or hostile
// file can neither exhaust the machine nor run for hours.

#include <cstddef>

namespace ferro::bounds {

/// Largest YAML or CSV input [bytes]. The largest real file is a calibrated field map: at the
/// largest grid below (kMaxFitCells) it is ≈ 2.5 MB; a scenario or rig is a few hundred bytes.
constexpr std::size_t kMaxInputFileBytes = 8u << 20;
/// Most YAML nodes (scalars, lists, mappings) in one file: the largest field map has ≈ 110 000;
/// yaml-cpp spends ≈ 0.5 kB and a few µs on each, so this caps a file at ≈ 150 MB and ≈ 1 s.
constexpr std::size_t kMaxYamlNodes = 300000;
/// Deepest nesting of YAML lists and mappings; Ferro's files go four deep.
constexpr int kMaxYamlDepth = 32;
/// Longest text Ferro quotes back in a message [characters]: enough to recognise a value.
constexpr std::size_t kMaxQuotedChars = 80;

/// Most knot cells of a calibrated field map, fitted or read (intervals_x × intervals_y):
/// 100 × 100 cells of 1 mm cover the paper's 10 cm grid at ten times its useful resolution.
/// The fit's normal equations grow with the square of the cells' count per side.
constexpr long kMaxFitCells = 10000;
/// Most rows of a measurement CSV: a 1 mm grid over 10 cm for five coils is 50 000.
constexpr std::size_t kMaxMeasurementRows = 200000;

/// Most pixels of the rig camera's frame (width × height): 4 Mpx is 20 times the paper's
/// 512 × 384 camera; every frame is rendered, tracked and perhaps written at that size.
constexpr long kMaxCameraPixels = 4L << 20;
/// A camera frame's side [px] and frame rate [1/s]: the rig file's bounds, and a V4L2
/// device's asked-for mode (`--camera N:width=…`).
constexpr int kMinCameraSidePx = 16;
constexpr int kMaxCameraSidePx = 16384;
constexpr double kMaxCameraFps = 10000.0;

}  // namespace ferro::bounds
