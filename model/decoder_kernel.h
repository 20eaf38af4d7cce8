// The CVAE decoder's recurrence for inference on Eigen, without LibTorch (issue 17: at K = 50 a
// decoder step is a handful of [K x 256] products, where LibTorch's per-operator overhead and
// its generic BLAS cost more than the arithmetic). The same numbers as CvaeImpl::fastStep
// (tested to match it within 1e-5): a GRU cell whose input term of the history encoding is
// computed once per batch, then the decoder MLP (tanh after every layer) and the
// output layer, residual or not.
//
// Torch-free and Eigen-free in this header: decoder_kernel.cpp is compiled for the build
// machine's instruction set (CMake option MOJO_NATIVE_KERNELS, on by default), and no Eigen type
// may cross into translation units compiled without it.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace mojo::model {

// Weights laid out for row-vector products x [K, in] * W [in, out], row-major.
struct DecoderKernelWeights {
  int hidden = 0;           // H
  int latent_dims = 0;      // L: the per-frame latent's width
  int dims = 0;             // D: the output (and y_prev) width
  std::vector<float> w_hh;  // [H, 3H]: the GRU cell's weight_hh transposed (gates r, z, n)
  std::vector<float> b_hh;  // [3H]
  // The cell's input [h_x, z_i, y_prev] split into weight_ih's column blocks, transposed.
  std::vector<float> w_h;   // [H, 3H]
  std::vector<float> w_z;   // [L, 3H]
  std::vector<float> w_y;   // [D, 3H]
  std::vector<float> b_ih;  // [3H]
  struct Layer {
    int in = 0, out = 0;
    std::vector<float> w;  // [in, out]
    std::vector<float> b;  // [out]
    bool tanh = true;
  };
  std::vector<Layer> head;  // the decoder MLP (tanh) and the output layer (no tanh), in order
  bool residual = true;     // y_i = y_prev + head(state) instead of head(state)
  // With residual: also + the horizontal (x, y) step of y_prev's point centroid since the frame
  // before (CvaeOptions::carry_velocity; D = 3 x points).
  bool carry_velocity = false;
  bool carry_history = false;  // the step of the first frame (x[-1] - x[-2]) at every frame

  // Empty when consistent, else what is wrong (shapes of every array).
  std::string check() const;
};

// The weights (immutable once built, so one kernel may serve several threads); each batch of
// samples gets its own Batch with its work buffers.
class DecoderKernel {
 public:
  explicit DecoderKernel(DecoderKernelWeights weights);  // throws std::invalid_argument
  ~DecoderKernel();
  DecoderKernel(const DecoderKernel&) = delete;
  DecoderKernel& operator=(const DecoderKernel&) = delete;

  class Batch {
   public:
    Batch(Batch&&) noexcept;
    Batch& operator=(Batch&&) noexcept;
    ~Batch();
    // Frame i (0 .. F-1, in order): y_prev [K, D] -> y [K, D] (may alias y_prev).
    void step(int i, const float* y_prev, float* y);
    // All F frames without projection: y0 [K, D] (the last observed frame) -> out [F, K, D].
    void run(const float* y0, float* out);
    int samples() const { return samples_; }
    int frames() const { return frames_; }

   private:
    friend class DecoderKernel;
    struct Buffers;
    Batch(const DecoderKernel* kernel, int samples, int frames, const float* h_x,
          const float* latents, const float* state, const float* y_before);
    const DecoderKernel* kernel_;  // not owned: the kernel outlives its batches
    int samples_ = 0, frames_ = 0;
    std::unique_ptr<Buffers> buffers_;  // Eigen work matrices (defined in the .cpp only)
  };

  // Begins K samples of F frames: h_x [K, H] the history's encoding, latents [F, K, L] the
  // per-frame latents (CvaeImpl::latentsPerFrame), state [K, H] the initial hidden state,
  // y_before [K, D] the frame before the first y_prev (required with carry_velocity, else
  // ignored). Copies what it needs.
  Batch start(int samples, int frames, const float* h_x, const float* latents, const float* state,
              const float* y_before = nullptr) const;

  int hidden() const { return weights_.hidden; }
  int dims() const { return weights_.dims; }
  // The instruction set decoder_kernel.cpp was compiled for ("AVX-512", "AVX2+FMA", "SSE2").
  static const char* instructionSet();

 private:
  struct Weights;
  DecoderKernelWeights weights_;
  std::unique_ptr<Weights> eigen_;  // the same weights as aligned Eigen matrices
};

}  // namespace mojo::model
