// SMPL-family model files (.npz; users bring their own, never shipped): SMPL, SMPL-H, SMPL-X,
// neutral/male/female, 10 to 400 shape directions, and the built-in body in the same layout.
// Keys read: v_template, f, shapedirs, posedirs, J_regressor, weights, kintree_table, and
// hands_components{l,r}, hands_mean{l,r}; everything else is ignored.
//
// Official .pkl files hold chumpy/scipy objects; convert them once with Python (README, "Body
// model files"): np.savez(out, **{k: np.array(v) for k, v in pickle.load(f, encoding='latin1')
// .items() if k in KEYS}), densifying J_regressor with .toarray().
#pragma once

#include <string>

#include "engine/body/body_model.h"
#include "engine/io/npz.h"
#include "engine/util/option_table.h"

namespace mojo::engine {

struct BodyModelLoadOptions {
  int max_shapes = 300;  // shape directions kept (SMPL-X v1.1 stores 300 shape + 100 expression)
  Status validate() const;
};
// Its fields, declared once (engine/util/option_table.h): ranges, `mojo body` flags.
const OptionTable<BodyModelLoadOptions>& bodyModelLoadOptionTable();

Expected<BodyModel> loadBodyModel(const std::string& path,
                                  const BodyModelLoadOptions& options = {});
Expected<BodyModel> bodyModelFromNpz(const NpzFile& npz, const BodyModelLoadOptions& options = {});
// Writes the arrays in the same npz layout (atomically), deflate-compressed when asked.
Status saveBodyModel(const BodyModel& model, const std::string& path, bool compress = false);

}  // namespace mojo::engine
