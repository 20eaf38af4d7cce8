#include "model/cvae.h"

#include <cmath>

#include "model/dct_basis.h"
#include "model/distributed.h"

namespace mojo::model {

torch::nn::Sequential tanhMlp(int in, const std::vector<int>& widths) {
  torch::nn::Sequential s;
  for (int w : widths) {
    s->push_back(torch::nn::Linear(in, w));
    s->push_back(torch::nn::Tanh());
    in = w;
  }
  return s;
}

int64_t parameterCount(const torch::nn::Module& module) {
  int64_t n = 0;
  for (const auto& p : module.parameters()) n += p.numel();
  return n;
}

CvaeImpl::CvaeImpl(const CvaeOptions& o) : options_(o) {
  TORCH_CHECK(o.validate().ok(), "invalid CVAE options: ", o.validate().error().message());
  const int D = o.input_dims, H = o.hidden, L = o.latent_dims;
  past_ = register_module("past_encoder", torch::nn::GRU(torch::nn::GRUOptions(D, H)));
  future_ = register_module("future_encoder", torch::nn::GRU(torch::nn::GRUOptions(D, H)));
  encoder_mlp_ = register_module("encoder_mlp", tanhMlp(2 * H, o.encoder_mlp));
  mu_ = register_module("mu", torch::nn::Linear(o.encoder_mlp.back(), L));
  logvar_ = register_module("logvar", torch::nn::Linear(o.encoder_mlp.back(), L));
  std::vector<int> init = o.decoder_mlp;
  init.push_back(H);
  decoder_init_ = register_module("decoder_init", tanhMlp(H, init));
  cell_ =
      register_module("decoder_cell", torch::nn::GRUCell(torch::nn::GRUCellOptions(D + H + L, H)));
  decoder_mlp_ = register_module("decoder_mlp", tanhMlp(H, o.decoder_mlp));
  out_ = register_module("decoder_out", torch::nn::Linear(o.decoder_mlp.back(), D));
  dct_ = register_buffer("dct", dctMatrix(o.future_frames));
}

torch::Tensor CvaeImpl::encodePast(const torch::Tensor& x) {
  auto [out, h] = past_->forward(x);
  return h[0];  // [B, H]
}

std::pair<torch::Tensor, torch::Tensor> CvaeImpl::encodeFuture(const torch::Tensor& h_x,
                                                               const torch::Tensor& y) {
  auto [h_y, last] = future_->forward(y);  // [F, B, H], [1, B, H]
  torch::Tensor features;
  if (options_.latent_mode == "global") {
    features = torch::cat({h_x, last[0]}, -1).unsqueeze(0);  // [1, B, 2H]
  } else {
    features = torch::cat({h_x.unsqueeze(0).expand({h_y.size(0), -1, -1}), h_y}, -1);  // [F, B, 2H]
    if (options_.dct) features = torch::einsum("wt,tbc->wbc", {dct_, features});
  }
  auto h = encoder_mlp_->forward(features);
  return {mu_->forward(h), logvar_->forward(h)};
}

torch::Tensor CvaeImpl::latentsPerFrame(const torch::Tensor& z) {
  const int64_t F = options_.future_frames;
  if (options_.latent_mode == "global") return z.expand({F, -1, -1});
  if (options_.dct) return torch::einsum("wt,wbc->tbc", {dct_, z});  // D^T Z
  return z;
}

torch::Tensor CvaeImpl::initialState(const torch::Tensor& h_x) {
  return decoder_init_->forward(h_x);
}

torch::Tensor CvaeImpl::carryStep(const torch::Tensor& y_prev,
                                  const torch::Tensor& y_before) const {
  const int64_t B = y_prev.size(0), D = y_prev.size(1);
  // The centroid's step [B, 1, 3] with its vertical (z) part removed, for every point.
  const auto step = (y_prev - y_before).reshape({B, D / 3, 3}).mean(1, /*keepdim=*/true);
  const auto horizontal = torch::tensor({1.0f, 1.0f, 0.0f}, y_prev.options()).view({1, 1, 3});
  return (step * horizontal).expand({B, D / 3, 3}).reshape({B, D});
}

torch::Tensor CvaeImpl::output(const torch::Tensor& y_prev, const torch::Tensor& carry,
                               const torch::Tensor& delta) const {
  if (!options_.residual) return delta;
  if (!options_.carry_velocity) return y_prev + delta;
  TORCH_CHECK(carry.defined(), "carry_velocity needs the frame before y_prev");
  return y_prev + delta + carry;
}

torch::Tensor CvaeImpl::decodeStep(const torch::Tensor& h_x, const torch::Tensor& z_i,
                                   const torch::Tensor& y_prev, const torch::Tensor& carry,
                                   torch::Tensor* state) {
  *state = cell_->forward(torch::cat({h_x, z_i, y_prev}, -1), *state);
  auto delta = out_->forward(decoder_mlp_->forward(*state));
  return output(y_prev, carry, delta);
}

torch::Tensor CvaeImpl::decode(const torch::Tensor& x, const torch::Tensor& h_x,
                               const torch::Tensor& z) {
  const auto zf = latentsPerFrame(z);
  torch::Tensor state = initialState(h_x);
  const int64_t P = x.size(0);
  torch::Tensor y_prev = x[P - 1], carry;
  const bool running = options_.carry_velocity && options_.carry_mode == "running";
  if (options_.carry_velocity) carry = carryStep(y_prev, P > 1 ? x[P - 2] : x[P - 1]);
  std::vector<torch::Tensor> ys;
  for (int64_t i = 0; i < options_.future_frames; ++i) {
    auto y = decodeStep(h_x, zf[i], y_prev, carry, &state);
    if (running) carry = carryStep(y, y_prev);
    y_prev = y;
    ys.push_back(y);
  }
  return torch::stack(ys);
}

CvaeImpl::FastDecoder CvaeImpl::startFastDecode(const torch::Tensor& h_x, const torch::Tensor& z,
                                                const torch::Tensor& y_before) {
  torch::NoGradGuard no_grad;
  const int64_t H = options_.hidden, L = options_.latent_dims;
  const auto& w_ih = cell_->weight_ih;  // [3H, H + L + D], input order [h_x, z_i, y_prev]
  FastDecoder d;
  d.w_y_t = w_ih.slice(1, H + L).t().contiguous();
  d.w_hh_t = cell_->weight_hh.t().contiguous();
  d.base = torch::addmm(cell_->bias_ih, h_x, w_ih.slice(1, 0, H).t());    // [B, 3H]
  d.gz = torch::matmul(latentsPerFrame(z), w_ih.slice(1, H, H + L).t());  // [F, B, 3H]
  d.state = initialState(h_x);
  d.y_before = y_before;
  TORCH_CHECK(!options_.carry_velocity || y_before.defined(),
              "carry_velocity needs the frame before the first y_prev");
  return d;
}

torch::Tensor CvaeImpl::fastStep(FastDecoder* d, int64_t i, const torch::Tensor& y_prev) {
  torch::NoGradGuard no_grad;
  const auto gi = d->base + d->gz[i] + torch::mm(y_prev, d->w_y_t);
  const auto gh = torch::addmm(cell_->bias_hh, d->state, d->w_hh_t);
  const auto gi3 = gi.chunk(3, 1), gh3 = gh.chunk(3, 1);
  const auto r = torch::sigmoid(gi3[0] + gh3[0]);
  const auto u = torch::sigmoid(gi3[1] + gh3[1]);
  const auto n = torch::tanh(gi3[2] + r * gh3[2]);
  d->state = (1 - u) * n + u * d->state;
  const auto delta = out_->forward(decoder_mlp_->forward(d->state));
  if (options_.carry_velocity && (!d->carry.defined() || options_.carry_mode == "running"))
    d->carry = carryStep(y_prev, d->y_before);
  auto y = output(y_prev, d->carry, delta);
  d->y_before = y_prev;
  return y;
}

namespace {

std::vector<float> toVector(const torch::Tensor& t) {
  const auto c = t.detach().to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

DecoderKernelWeights::Layer kernelLayer(const torch::nn::LinearImpl& linear, bool tanh) {
  DecoderKernelWeights::Layer l;
  l.in = static_cast<int>(linear.weight.size(1));
  l.out = static_cast<int>(linear.weight.size(0));
  l.w = toVector(linear.weight.t());
  l.b = toVector(linear.bias);
  l.tanh = tanh;
  return l;
}

}  // namespace

DecoderKernelWeights CvaeImpl::kernelWeights() {
  torch::NoGradGuard no_grad;
  const int64_t H = options_.hidden, L = options_.latent_dims;
  DecoderKernelWeights w;
  w.hidden = static_cast<int>(H);
  w.latent_dims = static_cast<int>(L);
  w.dims = options_.input_dims;
  w.w_hh = toVector(cell_->weight_hh.t());
  w.b_hh = toVector(cell_->bias_hh);
  w.w_h = toVector(cell_->weight_ih.slice(1, 0, H).t());
  w.w_z = toVector(cell_->weight_ih.slice(1, H, H + L).t());
  w.w_y = toVector(cell_->weight_ih.slice(1, H + L).t());
  w.b_ih = toVector(cell_->bias_ih);
  for (auto& m : *decoder_mlp_) {
    if (auto* linear = m.ptr()->as<torch::nn::Linear>())
      w.head.push_back(kernelLayer(*linear, true));
  }
  w.head.push_back(kernelLayer(*out_, false));
  w.residual = options_.residual;
  w.carry_velocity = options_.carry_velocity;
  w.carry_history = options_.carry_mode == "history";
  return w;
}

DecoderKernel::Batch CvaeImpl::startKernel(const DecoderKernel& kernel, const torch::Tensor& h_x,
                                           const torch::Tensor& z, const torch::Tensor& y_before) {
  torch::NoGradGuard no_grad;
  const auto h = h_x.contiguous();
  const auto latents = latentsPerFrame(z).contiguous();  // [F, K, L]
  const auto state = initialState(h).contiguous();       // [K, H]
  torch::Tensor before;
  if (y_before.defined()) before = y_before.to(torch::kFloat32).contiguous();
  return kernel.start(static_cast<int>(h.size(0)), static_cast<int>(latents.size(0)),
                      h.data_ptr<float>(), latents.data_ptr<float>(), state.data_ptr<float>(),
                      before.defined() ? before.data_ptr<float>() : nullptr);
}

torch::Tensor CvaeImpl::decodeFast(const torch::Tensor& x, const torch::Tensor& h_x,
                                   const torch::Tensor& z) {
  torch::NoGradGuard no_grad;
  const int64_t P = x.size(0);
  FastDecoder d = startFastDecode(h_x, z, P > 1 ? x[P - 2] : x[P - 1]);
  torch::Tensor y_prev = x[P - 1];
  std::vector<torch::Tensor> ys;
  for (int64_t i = 0; i < options_.future_frames; ++i) {
    y_prev = fastStep(&d, i, y_prev);
    ys.push_back(y_prev);
  }
  return torch::stack(ys);
}

CvaeForward CvaeImpl::forward(const torch::Tensor& x, const torch::Tensor& y,
                              const torch::Tensor& eps) {
  CvaeForward out;
  const auto h_x = encodePast(x);
  std::tie(out.mu, out.logvar) = encodeFuture(h_x, y);
  const auto z =
      out.mu + torch::exp(0.5 * out.logvar) * (eps.defined() ? eps : torch::randn_like(out.mu));
  out.y = decode(x, h_x, z);
  return out;
}

CvaeLossTerms CvaeImpl::loss(const torch::Tensor& x, const torch::Tensor& y, const CvaeForward& out,
                             const BatchShard* shard, double kld_scale) const {
  const auto& o = options_;
  // With a shard: mean terms scaled by the shard's fraction, sums divided by the global batch,
  // so the processes' terms add up to the global batch's.
  const double f = shard ? shard->fraction : 1.0;
  const double B =
      shard && shard->global_batch > 0 ? shard->global_batch : static_cast<double>(y.size(1));
  const double live = f > 0 ? 1.0 : 0.0;
  CvaeLossTerms t;
  const double kld_weight = o.kld_weight * kld_scale;
  torch::Tensor rec, kld;
  if (o.reconstruction == "l1_mean") {
    rec = (y - out.y).abs().mean();
    kld = 0.5 * (-1 - out.logvar + out.mu.pow(2) + out.logvar.exp()).mean();
    if (shard) rec = rec * f, kld = kld * f;
  } else {
    rec = (y - out.y).pow(2).sum() / B;
    kld = 0.5 * (-1 - out.logvar + out.mu.pow(2) + out.logvar.exp()).sum() / B;
    if (shard) rec = rec * live, kld = kld * live;
  }
  torch::Tensor total = rec, vel, first;
  if (o.velocity_weight > 0) {
    const auto dy = y.slice(0, 1) - y.slice(0, 0, -1);
    const auto dr = out.y.slice(0, 1) - out.y.slice(0, 0, -1);
    vel = (dy - dr).abs().mean();
    if (shard) vel = vel * f;
    total = total + o.velocity_weight * vel;
  }
  if (o.first_frame_weight > 0) {
    first = (x[x.size(0) - 1] - out.y[0]).pow(2).sum() / B;
    if (shard) first = first * live;
    total = total + o.first_frame_weight * first;
  }
  std::vector<double> v = {rec.item<double>(), vel.defined() ? vel.item<double>() : 0.0,
                           first.defined() ? first.item<double>() : 0.0, kld.item<double>()};
  if (shard && shard->sum) {
    shard->sum(&v);
    // The robust KLD of the global mean s: its gradient is psi'(s) = s / sqrt(1 + s^2) times
    // the gradient of s, which is the sum of the shards' kld terms.
    const double s = v[3];
    const double slope = o.robust_kld ? s / std::sqrt(1 + s * s) : 1.0;
    total = total + kld_weight * slope * kld;
    t.total_value = v[0] + o.velocity_weight * v[1] + o.first_frame_weight * v[2] +
                    kld_weight * (o.robust_kld ? std::sqrt(1 + s * s) - 1 : s);
  } else {
    const auto k = o.robust_kld ? torch::sqrt(1 + kld.pow(2)) - 1 : kld;
    total = total + kld_weight * k;
    t.total_value = total.item<double>();
  }
  t.reconstruction = v[0], t.velocity = v[1], t.first_frame = v[2], t.kld = v[3];
  t.total = total;
  return t;
}

}  // namespace mojo::model
