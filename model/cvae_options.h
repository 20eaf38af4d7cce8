// The options of every CVAE variant of the MOJO paper, one code base (docs/method.md sections
// 3-4). Presets: "mojo" (latent DCT space, robust KLD, residual decoder, velocity loss),
// "mojo_dct" (the same without the DCT: per-frame latents), "vae_dct" (DLow's CVAE with the latent
// DCT space and robust KLD, no residual, first-frame loss instead of velocity), "vanilla" (DLow-
// style CVAE on markers: one 128-d latent from the future's last hidden state, residual decoder,
// plain KLD weight 0.1) and "dlow" (the original DLow CVAE: H = 128, no residual, SSE / B +
// 1000 |X[-1] - Y0|^2 / B + 0.1 KL). Torch-free, so the app and tests can use it.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/util/option_table.h"

namespace mojo::model {

struct CvaeOptions {
  std::string variant = "mojo";  // the preset it came from (recorded)
  int input_dims = 123;          // D: 3 x markers (41 -> 123), 66 for the 22 joints
  int past_frames = 15;
  int future_frames = 45;
  int hidden = 256;  // GRU width H
  std::vector<int> encoder_mlp = {300, 200};
  std::vector<int> decoder_mlp = {300, 200};
  // Latents: "sequence" = one per future frame from every future hidden state (MOJO), "global" =
  // one from the future's last hidden state (DLow).
  std::string latent_mode = "sequence";
  int latent_dims = 16;  // per band (sequence) or in total (global)
  bool dct = true;       // sequence latents live in DCT bands (MOJO); false: per frame (MOJO-DCT)
  bool residual = true;  // y_i = y_prev + delta
  // With residual: y_i = y_prev + delta + v, v = the horizontal (x, y) step of the centroid of
  // y_prev's points (y_prev - y_before, y_before = x[-2] at the first frame), added to every
  // point: a zero delta carries the body on at its current ground velocity instead of stopping
  // (issue 13's diagnosis: the history pathway learns to stand). Needs D = 3 x points.
  bool carry_velocity = false;
  // Which step carry_velocity adds: "running" = the decoder's own last step (y_prev - y_before,
  // so a velocity error persists), "history" = the history's last step (x[-1] - x[-2]) at every
  // frame (the decoder's delta then says how the motion departs from constant velocity).
  std::string carry_mode = "running";
  // Loss: reconstruction "l1_mean" (mean |Y - Y_rec|) or "sse_batch" (squared error summed,
  // divided by the batch); velocity_weight * mean |dY - dY_rec|; first_frame_weight *
  // |x_M - y_0|^2 (summed over dims, batch mean); kld_weight * KLD, robust (sqrt(1 + s^2) - 1) or
  // plain; KLD = 0.5 * mean over latent elements (l1_mean) or sum / B (sse_batch).
  std::string reconstruction = "l1_mean";
  double velocity_weight = 3.0;
  double first_frame_weight = 0.0;
  double kld_weight = 1.0;
  bool robust_kld = true;

  static engine::Expected<CvaeOptions> preset(const std::string& name, int input_dims);
  engine::Status validate() const;
  std::string toJson() const;  // a JSON object
  static engine::Expected<CvaeOptions> fromJson(const std::string& json);
  // Latent tensor shape per sample: [bands or frames, latent_dims] or [1, latent_dims].
  int latentSteps() const { return latent_mode == "sequence" ? future_frames : 1; }
};

// Every field declared once (engine/util/option_table.h): JSON, ranges (validate adds that dct
// needs sequence latents). A new option is one line there.
const engine::OptionTable<CvaeOptions>& cvaeOptionTable();

}  // namespace mojo::model
