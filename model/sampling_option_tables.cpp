#include "model/sampling_option_tables.h"

namespace mojo::model {

const engine::OptionTable<SampleOptions>& sampleOptionTable() {
  static const engine::OptionTable<SampleOptions> table = [] {
    using O = SampleOptions;
    engine::OptionTable<O> t("sample");
    t.integer("samples", &O::samples, 1, 10000, "K", "number of futures");
    t.integer("bands", &O::bands, -1, 10000, "L",
              "bands driven by DLow (-1: the model's; 0: plain N(0, I))");
    t.boolean("dlow", &O::dlow, "sample every band from N(0, I) even with a DLow model")
        .withFlag("no-dlow")
        .negated();
    t.boolean("normalize_size", &O::normalize_size,
              "do not scale the history to the model's training body size")
        .withFlag("no-normalize-size")
        .negated();
    t.integer("seed", &O::seed, "S", "random seed");
    return t;
  }();
  return table;
}

const engine::OptionTable<PredictOptions>& predictOptionTable() {
  static const engine::OptionTable<PredictOptions> table = [] {
    using O = PredictOptions;
    engine::OptionTable<O> t("predict");
    t.integer("samples", &O::samples, "K", "number of futures");
    t.integer("bands", &O::bands, "L", "DLow bands (-1: the model's; 0: N(0, I))");
    t.boolean("dlow", &O::dlow, "sample every band from N(0, I)").withFlag("no-dlow").negated();
    t.boolean("projection", &O::projection, "recursive projection").onOff();
    t.boolean("contacts", &O::contacts,
              "contacts in the projection fit: hands out of the torso, the body above the floor")
        .onOff();
    t.boolean("normalize_size", &O::normalize_size,
              "scale the history to the model's training body size for the network (body size)")
        .onOff();
    t.boolean("fit_unprojected", &O::fit_unprojected,
              "with projection off, still fit a body to every output frame");
    t.integer("partial_every", &O::partial_every, "N",
              "decoder steps between partial results (0: none)");
    t.integer("seed", &O::seed, "S", "random seed");
    t.integer("threads", &O::threads, "N", "fitting threads (0 = all cores)");
    t.integer("fit_thread_nice", &O::fit_thread_nice, "N",
              "nice increment of the fitting threads but the caller's (0 to 19)");
    t.integer("shape_frames", &O::shape_frames, "N",
              "observed frames the body shape is estimated from");
    return t;
  }();
  return table;
}

}  // namespace mojo::model
