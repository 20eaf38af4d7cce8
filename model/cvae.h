// The CVAE of every MOJO variant (options in cvae_options.h; docs/method.md section 3). Shapes
// are time-major: past x [P, B, D], future y [F, B, D]; latents z [S, B, L] with S = F bands or
// frames (sequence mode) or 1 (global mode). Coordinates are metres in the canonical frame.
#pragma once

#include <torch/torch.h>

#include "model/cvae_options.h"
#include "model/decoder_kernel.h"

namespace mojo::model {

// Linear layers with tanh after every layer (the last included): in -> widths...
torch::nn::Sequential tanhMlp(int in, const std::vector<int>& widths);

struct CvaeForward {
  torch::Tensor y;       // [F, B, D] reconstruction
  torch::Tensor mu;      // [S, B, L]
  torch::Tensor logvar;  // [S, B, L]
};

struct CvaeLossTerms {
  torch::Tensor total;     // scalar, what is minimised
  double total_value = 0;  // the global batch's loss (with a BatchShard: over all processes)
  double reconstruction = 0, velocity = 0, first_frame = 0, kld = 0;  // unweighted values
};

struct BatchShard;

class CvaeImpl : public torch::nn::Module {
 public:
  explicit CvaeImpl(const CvaeOptions& options);

  // h_x [B, H]: the past encoder's last hidden state.
  torch::Tensor encodePast(const torch::Tensor& x);
  // mu, logvar [S, B, L] of the future given the past.
  std::pair<torch::Tensor, torch::Tensor> encodeFuture(const torch::Tensor& h_x,
                                                       const torch::Tensor& y);
  // The future [F, B, D] from the past and latents z [S, B, L]: free-running, y_prev = x[-1] first.
  torch::Tensor decode(const torch::Tensor& x, const torch::Tensor& h_x, const torch::Tensor& z);
  // The same numbers for inference (no autograd): the GRU cell's input terms of h_x and of all
  // the latents are computed once instead of at every step.
  torch::Tensor decodeFast(const torch::Tensor& x, const torch::Tensor& h_x,
                           const torch::Tensor& z);
  // decodeFast one step at a time (recursive projection changes y_prev between steps).
  // y_before [B, D]: the frame before the first y_prev (x[-2]); needed with carry_velocity.
  struct FastDecoder {
    torch::Tensor base, gz, w_y_t, w_hh_t, state, y_before;
    torch::Tensor carry;  // [B, D]: what carry_velocity adds (set at the first step)
  };
  FastDecoder startFastDecode(const torch::Tensor& h_x, const torch::Tensor& z,
                              const torch::Tensor& y_before = {});
  torch::Tensor fastStep(FastDecoder* d, int64_t i, const torch::Tensor& y_prev);
  // The decoder's weights for DecoderKernel (a copy, for inference; decoder_kernel.h).
  DecoderKernelWeights kernelWeights();
  // A kernel batch for the K samples of h_x [K, H] and latents z [S, K, L]: the same numbers
  // as startFastDecode, the recurrence on Eigen (the kernel must come from kernelWeights()).
  // y_before [K, D] as for startFastDecode.
  DecoderKernel::Batch startKernel(const DecoderKernel& kernel, const torch::Tensor& h_x,
                                   const torch::Tensor& z, const torch::Tensor& y_before = {});
  // One decoder step: state [B, H] in/out; carry [B, D] what carry_velocity adds (carryStep;
  // undefined without it); returns y_i [B, D].
  torch::Tensor decodeStep(const torch::Tensor& h_x, const torch::Tensor& z_i,
                           const torch::Tensor& y_prev, const torch::Tensor& carry,
                           torch::Tensor* state);
  // carry_velocity's term [B, D]: the horizontal step of the points' centroid from y_before to
  // y_prev ([B, D] each), added to every point.
  torch::Tensor carryStep(const torch::Tensor& y_prev, const torch::Tensor& y_before) const;
  torch::Tensor initialState(const torch::Tensor& h_x);
  // The per-frame latent z_i [F, B, L] of latents z [S, B, L] (the inverse DCT for MOJO).
  torch::Tensor latentsPerFrame(const torch::Tensor& z);
  // Reconstruction with the reparameterisation trick (noise from the global generator).
  // eps [S, B, L]: the reparameterisation noise (undefined: drawn here).
  CvaeForward forward(const torch::Tensor& x, const torch::Tensor& y,
                      const torch::Tensor& eps = {});
  // With a shard (distributed.h), this process's part of a global batch's loss: its gradient
  // summed over the processes is the global batch's gradient; the values are global.
  // kld_scale multiplies the options' kld_weight (a KL warm-up, kldWarmupScale in
  // train_config.h); the terms report the KLD unweighted, the total with the scaled weight.
  CvaeLossTerms loss(const torch::Tensor& x, const torch::Tensor& y, const CvaeForward& out,
                     const BatchShard* shard = nullptr, double kld_scale = 1.0) const;

  const CvaeOptions& options() const { return options_; }

 private:
  // y_prev + delta (+ carry with carry_velocity), or delta.
  torch::Tensor output(const torch::Tensor& y_prev, const torch::Tensor& carry,
                       const torch::Tensor& delta) const;

  CvaeOptions options_;
  torch::nn::GRU past_{nullptr}, future_{nullptr};
  torch::nn::Sequential encoder_mlp_{nullptr}, decoder_init_{nullptr}, decoder_mlp_{nullptr};
  torch::nn::Linear mu_{nullptr}, logvar_{nullptr}, out_{nullptr};
  torch::nn::GRUCell cell_{nullptr};
  torch::Tensor dct_;  // [F, F] buffer (rows: bands)
};
TORCH_MODULE(Cvae);

// Number of trainable parameters.
int64_t parameterCount(const torch::nn::Module& module);

}  // namespace mojo::model
