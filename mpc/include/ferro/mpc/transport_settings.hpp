#pragma once
// Settings of automatic ball transport (paper III.B), loaded from the `transport` section of the
// controller settings file (config/controllers.yaml states every default; docs/transport.md
// explains them). `approach` is shared by both controllers: how the droplet gets behind the
// ball and when the ball counts as lost from it; `pid` is the paper's state machine; `nmpc` the
// contact-aware NMPC's cost (its grid and real-time limits are the `nmpc` section's).

#include <cmath>

#include "ferro/mpc/nmpc_settings.hpp"

namespace ferro::mpc {

struct TransportApproachSettings {
  /// Aspect ratio the droplet is given to push with (and to approach with, for the PID).
  double push_sigma = 2.0;
  /// Speed of the droplet's reference while it goes behind the ball [m/s].
  double approach_speed_m_s = 4e-3;
  /// Gap between the droplet's and the ball's surfaces at the staging point behind the ball,
  /// where the approach ends [m].
  double staging_gap_m = 1e-3;
  /// Gap between the surfaces when the droplet passes beside the ball [m].
  double side_gap_m = 1e-3;
  /// The approach ends within this distance of the staging point [m].
  double arrive_tolerance_m = 0.3e-3;
  /// The ball has left the droplet when their surfaces are further apart than this, or the
  /// droplet is no longer behind it, for detach_time_s [m], [s]. More than the staging gap and
  /// the arrive tolerance together, so that a droplet that has just arrived is not detached.
  double detach_gap_m = 1.5e-3;
  double detach_time_s = 0.2;
  /// The task is done when the ball is this close to the end of the path (arc length) [m].
  double done_tolerance_m = 0.2e-3;
  /// The direction the ball is pushed in, which the staging point lies behind and which
  /// "behind" is measured along: 0, the path's tangent at the ball (the paper's state machine,
  /// which corrects an offset with its own lateral shift); > 0, towards the path point this far
  /// [m] ahead of the ball's nearest one, so that a ball knocked off its path is approached from
  /// the side that pushes it back (the NMPC's, TransportNmpcSettings::return_lookahead_m).
  double return_lookahead_m = 0.0;
  /// ... turned by the part of the ball's offset beyond this band only [m].
  double return_dead_band_m = 0.0;
};

/// The paper's state machine: A approach, B adjust theta and D, C push one step.
struct PidTransportSettings {
  /// Length of one push of state C [m].
  double step_m = 1e-3;
  /// The push moves at this multiple of the path's speed, so that the stop-and-go of B and C
  /// keeps about the path's pace on average.
  double push_speed_factor = 1.5;
  /// Gap at which the droplet waits behind the ball in state B, short of pushing it [m]: the
  /// soft contact's force there (≈ 2.5e-9 N at 0.3 mm) is below the ball's friction.
  double hold_gap_m = 0.3e-3;
  /// B ends, and C begins, once the droplet is this close to its hold point and its long axis
  /// this close to the angle chosen, or after adjust_timeout_s [m], [rad], [s]. The paper's
  /// PID errs by ≈ 0.6 mm on its rig (IV.B) and still pushed the ball at 2.1 mm/s (IV.D): its
  /// tolerance cannot have been much tighter than its errors, or each 1 mm step would wait out
  /// the timeout (on the `paper` plant profile 0.25 mm halves the pace; docs/transport.md).
  double position_tolerance_m = 0.5e-3;
  double align_tolerance_rad = 10.0 * M_PI / 180.0;
  double adjust_timeout_s = 1.0;
  /// The rule [theta, D] = f(d): |d| below dead_band_m pushes straight (theta = 0, D = 0); while
  /// offset_gain |d| stays within convergence_fraction of the largest correctable offset a - b,
  /// theta is the critical angle theta_c1 of offset_gain |d| (inside the convergent range
  /// (theta_c1(|d|), theta_c2(|d|)), turned towards the path); beyond, the droplet shifts
  /// sideways to D = d + shift_margin_m (beyond the ball, Fig. 4(d)) and turns to the angle of
  /// the largest correctable offset, tan theta = sqrt(b / a) (Fig. 4(e)).
  double dead_band_m = 0.05e-3;
  double offset_gain = 2.0;
  double convergence_fraction = 0.8;
  double shift_margin_m = 0.5e-3;
};

/// Cost of the NMPC's transport problem (design §5), per 20 ms of horizon like NmpcWeights.
struct TransportNmpcWeights {
  /// Ball across and along the path from its reference [1/mm²]. The reference starts at the
  /// ball's own progress and runs ahead at the path's speed.
  double ball_cross_track_per_mm2 = 400.0;
  double ball_along_track_per_mm2 = 40.0;
  /// Extra weight on the last predicted ball position [1/mm²] (both directions).
  double terminal_ball_per_mm2 = 400.0;
  /// While pushing, the droplet keeps in touch with the ball: a droplet out of contact feels no
  /// gradient of the ball's cost at all. Cost per interval q w² softplus((gap - gap_ref) / w)²
  /// on the surface gap [mm] with the contact model: ≈ q (gap - gap_ref)² beyond gap_ref, and
  /// fading within the contact. Where round the ball the droplet touches is left free.
  double contact_gap_per_mm2 = 100.0;
  /// A light pull to the point behind the ball's reference while pushing, and the droplet
  /// towards the approach's carrot while approaching [1/mm²].
  double push_guide_per_mm2 = 0.0;
  double approach_per_mm2 = 100.0;
  /// While approaching, the ball is held where it is [1/mm²]: the droplet goes round it.
  double ball_hold_per_mm2 = 400.0;
  double droplet_velocity_per_mm2_s2 = 0.5;
  /// Field magnitude towards the one of push_sigma: q (|B|² − |B_σ|²)² / (4 |B_σ|²) [1/mT²].
  double field_magnitude_per_mt2 = 5.0;
  /// A soft preference for the paper's pushing orientation, the long axis across the path:
  /// q (B · t)² / |B_σ|² ≈ q sin²(axis from the path normal), per 20 ms. Without it the
  /// optimiser, left to the power cost, pushes with the droplet's tip, from which the ball
  /// slides off; at 20 it still did so at twice the paper's speed (docs/transport.md).
  double axis_across_path = 100.0;
  double power_per_w = 2e-3;
  double current_rate_per_a2 = 0.5;
  /// Clearance of what a push must not disturb (issue 15): the droplet's footprint (the
  /// contact's, through B_k) from every other tracked object and every obstacle, and the pushed
  /// object from the same; per interval and gap w s² softplus((margin - gap) / s)² with the
  /// margins and s of TransportNmpcSettings: ≈ w (margin - gap)² inside the margin, fading
  /// within a few s beyond it [1/mm²]. Larger than approach_per_mm2 and ball_hold_per_mm2, so
  /// that neither the carrot nor the ball's reference pulls the droplet into a neighbour
  /// (docs/nmpc.md, "Clearance").
  double droplet_clearance_per_mm2 = 1000.0;
  double ball_clearance_per_mm2 = 1000.0;
};

struct TransportNmpcSettings {
  TransportNmpcWeights weights;
  /// The NMPC's approach ends this close to the ball (instead of approach.staging_gap_m), about
  /// where the PID waits in its state B: a push that begins a millimetre short of the ball is a
  /// problem far from the approach's plan (the contact's force is exponential in the gap), and
  /// Ipopt needed more than its cold iteration cap for it [m].
  double staging_gap_m = 0.3e-3;
  /// The NMPC's push direction (TransportApproachSettings::return_lookahead_m): a ball d off its
  /// path, |d| beyond the dead band, is pushed at atan((|d| - band) / return_lookahead) towards
  /// it. Along the tangent, a ball knocked several millimetres aside was pushed along beside its
  /// path, and the droplet stood beside it "behind" along the tangent, in touch by the detach
  /// rule and unable to turn it (the offset line, docs/transport.md). Without the band every
  /// push turned with its ball's few tenths of a millimetre of error, and the sort round a wall
  /// and a post completed on 1 seed of 6 instead of 5 [m].
  double return_lookahead_m = 2e-3;
  double return_dead_band_m = 0.5e-3;
  /// The ball's reference moves along the path at the path's speed while pushing, but stays
  /// within this arc length of the ball's own progress: it neither runs away from a ball that
  /// was held up (an approach) nor falls behind one that went ahead [m].
  double reference_window_m = 0.5e-3;
  /// Wall-clock budget per solve [s]; the contact makes an iteration ≈ 1.5 times the tracking
  /// NMPC's, and the target is a p99 solve within 8 ms.
  double time_budget_s = 0.007;
  /// The transport problem's work on the reference machine (the virtual budget's clock; the
  /// budget's mode is NmpcSettings::budget_mode).
  /// Fitted as NmpcSettings::work_cost's, over 15 000 transport solves.
  WorkCost work_cost{285e-6, 330e-6, 45e-6, 160e-6};
  /// gap_ref and w of the contact-gap cost [m].
  double contact_gap_m = 0.15e-3;
  double contact_gap_width_m = 0.05e-3;
  /// Smoothing length of the contact in the prediction model [m]; 0 = the rig's (0.05 mm). A
  /// longer one lets the optimiser feel the ball from further away, at the price of a softer
  /// model. Twice the rig's: with the rig's, the push's first solves at the staging gap hit
  /// their iteration cap with the dynamics far from consistent and knocked the ball aside in 5
  /// of 20 offset starts; at 0.1 mm 2 of 20, and the ball rms halved on the paper's line and
  /// circle, the polyline and the fast circle; at 0.2 mm the model feels the ball so early that
  /// the droplet never touches it (docs/transport.md).
  double contact_smoothing_m = 0.1e-3;
  /// The clearance costs' margins and smoothing length s [m]. The droplet's contact pushes an
  /// object harder than its friction only within ≈ 0.25 mm (the rig's contact: 2.5e-9 N at
  /// 0.3 mm against 5e-9 N), and an object that touches another or a wall is pushed on; the
  /// margins keep twice that between the surfaces, s the margin's fifth.
  double droplet_clearance_m = 0.5e-3;
  double ball_clearance_m = 0.5e-3;
  double clearance_width_m = 0.1e-3;
};

struct TransportSettings {
  TransportApproachSettings approach;
  PidTransportSettings pid;
  TransportNmpcSettings nmpc;
};

}  // namespace ferro::mpc
