// `mojo train CONFIG.json` and `mojo train-dlow CONFIG.json`: train the CVAE or the DLow Q network
// (model/training.h) with a progress bar (loss terms, speed, ETA), a validation pass per epoch,
// log.csv and loss.svg in the run folder, atomic checkpoints and exact resume. Ctrl-C saves a
// checkpoint and exits; the same command resumes.
//
// The steps, in runTraining's order: the config read with the command line's overrides
// (readConfig, applyOverrides, applyGroup), `--workers N` handed to launchWorkers, otherwise
// the training run with a progress display (printProgress) and its summary printed
// (printTrainSummary).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <functional>
#include <map>
#include <string>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/io/temp_file.h"
#include "model/training.h"

extern char** environ;

namespace mojo::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void onTrainInterrupt(int) {
  g_stop.store(true);
  engine::installTempFileCleanup();
}

std::string duration(double s) {
  char b[32];
  if (s < 60)
    std::snprintf(b, sizeof b, "%.0fs", s);
  else if (s < 3600)
    std::snprintf(b, sizeof b, "%dm%02ds", int(s) / 60, int(s) % 60);
  else
    std::snprintf(b, sizeof b, "%dh%02dm", int(s) / 3600, (int(s) % 3600) / 60);
  return b;
}

// A free TCP port on the loopback interface (bound, read, closed).
int freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 29500;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = 29500;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

// `--workers N`: this program again as processes 0..N-1 of a group on the loopback interface,
// the same arguments plus --rank, --world-size and --master; waits for all. Ctrl-C reaches
// every process (one process group), and they stop together at the same step.
int launchWorkers(const std::vector<std::string>& args, int workers, std::string master,
                  const std::string& name) {
  if (master.empty()) master = "127.0.0.1:" + std::to_string(freeLoopbackPort());
  std::vector<std::string> base = {"/proc/self/exe", name};
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--workers" || args[i] == "--master") {
      ++i;  // and its value
      continue;
    }
    if (args[i].rfind("--workers=", 0) == 0 || args[i].rfind("--master=", 0) == 0) continue;
    base.push_back(args[i]);
  }
  std::printf("mojo %s: %d processes meeting at %s\n", name.c_str(), workers, master.c_str());
  std::fflush(stdout);
  std::vector<pid_t> pids;
  for (int r = 0; r < workers; ++r) {
    std::vector<std::string> argv = base;
    argv.insert(argv.end(), {"--rank", std::to_string(r), "--world-size", std::to_string(workers),
                             "--master", master});
    if (r > 0) argv.push_back("--quiet");
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    pid_t pid = 0;
    if (::posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, c.data(), environ) != 0) {
      std::fprintf(stderr, "mojo %s: cannot start process %d\n", name.c_str(), r);
      for (pid_t p : pids) ::kill(p, SIGTERM);
      return 1;
    }
    pids.push_back(pid);
  }
  std::signal(SIGINT, SIG_IGN);  // the workers get Ctrl-C themselves and save a checkpoint
  int worst = 0;
  for (pid_t p : pids) {
    int status = 0;
    while (::waitpid(p, &status, 0) < 0 && errno == EINTR) {
    }
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code != 0 && worst == 0) {
      worst = code;
      // One process failed: the others would wait for it at the next step.
      for (pid_t q : pids)
        if (q != p) ::kill(q, SIGTERM);
    }
  }
  engine::installTempFileCleanup();
  return worst;
}

// The config fields the command line overrides (their ranges are the config's: validate()), and
// those that join a data-parallel group.
const std::vector<std::string> kOverrides = {"out", "epochs", "threads", "device", "max_steps"};
const std::vector<std::string> kGroup = {"rank", "world_size", "master"};

CommandLine trainCommandLine(const std::string& name, const std::string& kind) {
  return CommandLine(
      "mojo " + name + " [options] CONFIG.json",
      std::string(
          kind == "cvae"
              ? "Trains a MOJO CVAE (variants: mojo, mojo_dct, vae_dct, vanilla, dlow) on a\n"
                "dataset made by mojo prepare."
              : "Trains DLow's Q network on the lowest L latent bands of a trained CVAE\n"
                "(frozen).") +
          " CONFIG is JSON: every field of docs/training.md, defaults\n"
          "reproducing the paper. Options below override the file. A run folder with a\n"
          "checkpoint of the same config is resumed exactly.",
      joinSpecs(
          {overrideSpecs(model::trainConfigTable(), kOverrides),
           {{"workers", "N",
             "data-parallel: start N local processes splitting every batch "
             "(docs/training.md)",
             "1"}},
           overrideSpecs(model::trainConfigTable(), kGroup),
           {{"quiet", "", "no progress bar", ""},
            {"force", "",
             "replace a finished run's files in the folder (a checkpoint resumes anyway)", ""}}}));
}

// An integer option within [lo, hi] into `out`; absent leaves `out` and is fine.
bool integerOption(const CommandLine& cl, const char* opt, long lo, long hi, long* out) {
  if (!cl.has(opt)) return true;
  auto v = cl.getInt(opt);
  if (!v.ok() || *v < lo || *v > hi) return false;
  *out = *v;
  return true;
}

// The config file, which must be of this command's kind, with --force.
engine::Expected<model::TrainConfig> readConfig(const CommandLine& cl, const std::string& kind) {
  auto config = model::TrainConfig::load(cl.positional()[0]);
  if (!config.ok()) return config.error();
  if (config->kind != kind)
    return engine::Error(cl.positional()[0] + " is a '" + config->kind + "' config; use mojo " +
                         (config->kind == "cvae" ? "train" : "train-dlow"));
  config->force = cl.has("force");
  return config;
}

// --out, --epochs (which also caps the epochs at a fixed learning rate), --threads,
// --max-steps and --device over the config's.
engine::Status applyOverrides(const CommandLine& cl, model::TrainConfig* config) {
  MOJO_RETURN_IF_ERROR(applyOptions(cl, model::trainConfigTable(), config, kOverrides));
  if (cl.has("epochs")) config->lr_fixed_epochs = std::min(config->lr_fixed_epochs, config->epochs);
  return {};
}

// The data-parallel group: --rank, --world-size and --master join one; `workers` gets
// --workers (processes this command starts itself).
engine::Status applyGroup(const CommandLine& cl, model::TrainConfig* config, long* workers) {
  if (!integerOption(cl, "workers", 1, 256, workers))
    return engine::Error("--workers: expected 1 to 256");
  if (cl.has("workers") && (cl.has("rank") || cl.has("world-size")))
    return engine::Error(
        "--workers starts the processes itself; --rank and --world-size join a group");
  if (cl.has("rank") != cl.has("world-size"))
    return engine::Error("--rank and --world-size go together (and --master)");
  return applyOptions(cl, model::trainConfigTable(), config, kGroup);
}

// " name value" for each loss term or validation figure.
std::string figureText(const std::map<std::string, double>& figures) {
  std::string text;
  for (const auto& [k, v] : figures) {
    char b[64];
    std::snprintf(b, sizeof b, " %s %.4g", k.c_str(), v);
    text += b;
  }
  return text;
}

// A line per finished epoch on stdout; on a terminal (`tty`) also a bar on stderr, redrawn
// after every step.
void printProgress(const model::TrainProgress& p, bool tty) {
  const std::string terms = figureText(p.terms);
  if (p.epoch_done) {
    const std::string val = figureText(p.validation);
    if (tty) std::fprintf(stderr, "\r\033[K");
    std::printf("epoch %d/%d  lr %.3g |%s | validation%s\n", p.epoch, p.epochs, p.lr, terms.c_str(),
                val.empty() ? " -" : val.c_str());
    std::fflush(stdout);
  } else if (tty) {
    const int width = 24;
    const int filled = static_cast<int>(width * p.batch_in_epoch / std::max(1L, p.steps_per_epoch));
    std::fprintf(stderr, "\r\033[K  epoch %d/%d [%s%s]%s | %.0f windows/s, ETA %s", p.epoch,
                 p.epochs, std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), terms.c_str(), p.windows_per_second,
                 duration(p.eta_seconds).c_str());
  }
}

void printTrainSummary(const model::TrainSummary& summary, const model::TrainConfig& config) {
  std::printf("%s after %d epoch(s), %ld steps, %s; %d training and %d validation windows%s\n",
              summary.interrupted ? "stopped (checkpoint saved; run the same command to resume)"
                                  : "finished",
              summary.epochs_done, summary.steps, duration(summary.seconds).c_str(),
              summary.train_windows, summary.validation_windows,
              summary.resumed ? " (resumed)" : "");
  if (config.loop_locomotion_seconds > 0)
    std::printf("locomotion loops: %d training sequences carried on, %ld frames added\n",
                summary.looped_sequences, summary.looped_frames);
  std::printf("run folder: %s (config.json, log.csv, loss.svg, checkpoint.pt%s)\n",
              config.out.c_str(), summary.interrupted ? "" : ", model.pt");
}

// `kind`: "cvae" (mojo train) or "dlow" (mojo train-dlow).
int runTraining(const std::vector<std::string>& args, const std::string& kind) {
  const std::string name = kind == "cvae" ? "train" : "train-dlow";
  const CommandFailure fail{name.c_str()};
  CommandLine cl = trainCommandLine(name, kind);
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1) return fail("expected one CONFIG.json (see --help)", 2);
  auto config = readConfig(cl, kind);
  if (!config.ok()) return fail(config.error().message(), 2);
  long workers = 1;
  if (auto st = applyOverrides(cl, &*config); !st.ok()) return fail(st.error().message(), 2);
  if (auto st = applyGroup(cl, &*config, &workers); !st.ok()) return fail(st.error().message(), 2);
  if (workers > 1) {
    config->world_size = static_cast<int>(workers);
    if (auto st = config->validate(); !st.ok()) return fail(st.error().message(), 2);
    return launchWorkers(args, static_cast<int>(workers), cl.has("master") ? cl.get("master") : "",
                         name);
  }
  if (auto st = config->validate(); !st.ok()) return fail(st.error().message(), 2);

  std::printf("mojo %s: %s\n  config: %s\n", name.c_str(), cl.positional()[0].c_str(),
              config->toJson().c_str());
  std::fflush(stdout);
  const bool tty = isatty(fileno(stderr)) && !cl.has("quiet");
  auto progress = [tty](const model::TrainProgress& p) { printProgress(p, tty); };
  std::signal(SIGINT, onTrainInterrupt);
  auto summary = model::runTraining(
      *config,
      config->rank == 0 ? std::function<void(const model::TrainProgress&)>(progress) : nullptr,
      &g_stop);
  engine::installTempFileCleanup();
  if (!summary.ok()) return fail(summary.error().message(), 1);
  if (config->rank != 0) return g_stop.load() ? 130 : 0;
  printTrainSummary(*summary, *config);
  return g_stop.load() ? 130 : 0;
}

}  // namespace

int runTrainCommand(const std::vector<std::string>& args) { return runTraining(args, "cvae"); }
int runTrainDlowCommand(const std::vector<std::string>& args) { return runTraining(args, "dlow"); }

}  // namespace mojo::app
