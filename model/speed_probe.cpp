#include "model/speed_probe.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "model/cvae.h"

namespace mojo::model {

double medianTrainStepSeconds(int batch, int repeats) {
  const int threads = torch::get_num_threads();
  torch::set_num_threads(1);
  torch::manual_seed(0);
  Cvae m(*CvaeOptions::preset("mojo", 123));
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-3));
  const auto x = 0.3 * torch::randn({15, batch, 123}), y = 0.3 * torch::randn({45, batch, 123});
  auto step = [&] {
    opt.zero_grad();
    auto out = m->forward(x, y);
    m->loss(x, y, out).total.backward();
    opt.step();
  };
  step();  // warm-up
  std::vector<double> t;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const auto a = std::chrono::steady_clock::now();
    step();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  torch::set_num_threads(threads);
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace mojo::model
