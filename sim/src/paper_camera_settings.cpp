#include "ferro/sim/sim_camera.hpp"

namespace ferro::sim {

// The paper's camera (IV.A: 512 x 384 px at 50 fps, 0.11 mm per pixel over the 70 mm dish) is a
// small industrial camera looking down on a lit petri dish. What follows is what such a picture
// shows beyond the ideal renderer, at the levels docs/estimation.md ("The paper camera") gives
// the reasons for.
SimCameraSettings paperCameraSettings() {
  SimCameraSettings s;
  // A 50 fps camera in room light exposes for most of its 20 ms frame.
  s.exposure_s = 0.010;
  // The lamp above and to one side is mirrored by the droplet's glossy dome: a spot near white.
  s.highlight_brightness = 1.2;
  s.highlight_radius_m = 1.2e-4;
  s.lamp_position_m = Eigen::Vector3d(-0.08, 0.10, 0.20);
  s.camera_height_m = 0.30;
  s.droplet_height_m = 1.0e-3;
  // The rim curves down to the floor and shows the lit surroundings as a grey ring.
  s.meniscus_brightness = 0.35;
  s.meniscus_width_m = 2.0e-4;
  s.meniscus_lamp_contrast = 0.3;
  // Mains lamps beat against the frame clock; a diffuser is never even.
  s.flicker = 0.015;
  s.uneven_light = 0.04;
  s.uneven_light_length_m = 8e-3;
  // A small sensor: read noise and shot noise, and optics softer than the ideal renderer's.
  s.noise_grey = 2.5;
  s.electrons_per_grey = 20.0;
  s.blur_sigma_px = 0.8;
  return s;
}

}  // namespace ferro::sim
