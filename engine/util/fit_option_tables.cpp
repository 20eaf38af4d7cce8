#include "engine/util/fit_option_tables.h"

namespace mojo::engine {

const OptionTable<MarkerFitOptions>& markerFitOptionTable() {
  static const OptionTable<MarkerFitOptions> table = [] {
    using O = MarkerFitOptions;
    OptionTable<O> t("fit options");
    t.number("pose_prior_weight", &O::pose_prior_weight, "W",
             "weight of the isotropic body pose prior (rad^2 against m^2)");
    t.number("hand_prior_weight", &O::hand_prior_weight, "W", "weight of the hand pose prior");
    t.number("learned_prior_weight", &O::learned_prior_weight, "W",
             "weight of the learned prior (Mahalanobis^2 against m^2)")
        .withFlag("prior-weight");
    t.number("joint_limit_weight", &O::joint_limit_weight, "W",
             "weight of the learned joint limits")
        .withFlag("limit-weight");
    t.number("function_tolerance", &O::function_tolerance, "TOL",
             "relative cost change that ends a stage");
    t.boolean("analytic_jacobian", &O::analytic_jacobian,
              "analytic Jacobians (off: Ceres' automatic differentiation)");
    // Contacts (the probe itself is a pointer, set by the caller).
    t.number("floor_height", &O::floor_height, -1e3, 1e3, "Y",
             "model y of the floor for contacts (m)");
    t.number("contact_weight", &O::contact_weight, 0, 1e6, "W",
             "weight of a contact point against a marker's");
    t.number("contact_margin", &O::contact_margin, 0, 0.1, "M",
             "how far outside a contact point is pulled (m)");
    t.integer("contact_rounds", &O::contact_rounds, 0, 10, "N", "contact rounds at most");
    t.integer("contact_iterations", &O::contact_iterations, 0, 1000, "N",
              "LM iterations per contact round");
    t.integer("contact_points", &O::contact_points, 0, 10000, "N",
              "contact points of each kind per round at most");
    return t;
  }();
  return table;
}

const OptionTable<PrepareOptions>& prepareOptionTable() {
  static const OptionTable<PrepareOptions> table = [] {
    using O = PrepareOptions;
    OptionTable<O> t("prepare options");
    t.number("fps", &O::fps, "FPS", "dataset frame rate");
    t.integer("past_frames", &O::past_frames, "N", "observed frames per window").withFlag("past");
    t.integer("future_frames", &O::future_frames, "N", "predicted frames per window")
        .withFlag("future");
    t.integer("stride", &O::stride, "N",
              "frames between window starts (0 = window length: no overlap)");
    t.boolean("mirror", &O::mirror, "also store a left/right mirrored copy of every window");
    t.boolean("sequences", &O::sequences,
              "do not store the clips whole (training then uses the fixed windows only)")
        .withFlag("no-sequences")
        .negated();
    t.integer("shape_copies", &O::shape_copies, "N",
              "body-shape augmentation: also store every training clip as N sequences on other "
              "training performers' bodies (0 to 16)");
    t.integer("threads", &O::threads, "N", "worker threads (0 = all cores)");
    t.text("units", &O::units, "UNIT", "length unit of the clips (see mojo info)");
    t.number("source_fps", &O::source_fps, "FPS",
             "the clips' true frame rate (0: from the files and tables)");
    t.text("amass_model", &O::amass_model, "MODEL.npz",
           "SMPL-X/SMPL-H file to evaluate AMASS .npz clips with");
    t.number("max_marker_jump", &O::max_marker_jump, "M",
             "drop windows with a frame-to-frame marker jump above this (metres)")
        .withFlag("max-jump");
    t.number("max_marker_accel", &O::max_marker_accel, "M",
             "drop windows with a marker second difference above this (m/frame^2)")
        .withFlag("max-accel");
    t.choice("ground", &O::ground, {"clip", "recorded"}, "MODE",
             "clip (each clip's floor from its lowest markers) or recorded (z = 0)");
    t.integer(
        "shape_frames", [](O& o) { return OptionSlot(&o.retarget.shape_frames); }, "N",
        "frames per skeleton for the shape fit");
    return t;
  }();
  return table;
}

const OptionTable<PosePriorLearnOptions>& posePriorLearnOptionTable() {
  static const OptionTable<PosePriorLearnOptions> table = [] {
    using O = PosePriorLearnOptions;
    OptionTable<O> t("pose prior");
    t.number("limit_quantile", &O::limit_quantile, "Q",
             "limits at quantiles Q and 1 - Q of each component");
    t.number("limit_margin", &O::limit_margin, "RAD", "radians added outside those quantiles");
    t.number("variance_floor", &O::variance_floor, "RAD2",
             "rad^2 added to the covariance diagonal (never singular)");
    return t;
  }();
  return table;
}

}  // namespace mojo::engine
