// The registry of `mojo` subcommands: one entry per command, used by dispatch and help.
#pragma once

#include <string>
#include <vector>

namespace mojo::app {

struct CliCommand {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);  // exit code
};

const std::vector<CliCommand>& cliCommands();

int runInfoCommand(const std::vector<std::string>& args);
int runBodyCommand(const std::vector<std::string>& args);
int runFitCommand(const std::vector<std::string>& args);
int runPrepareCommand(const std::vector<std::string>& args);
int runPriorCommand(const std::vector<std::string>& args);
int runTrainCommand(const std::vector<std::string>& args);
int runTrainDlowCommand(const std::vector<std::string>& args);
int runSampleCommand(const std::vector<std::string>& args);
int runModelInfoCommand(const std::vector<std::string>& args);
int runCalibrateSizeCommand(const std::vector<std::string>& args);
int runPredictCommand(const std::vector<std::string>& args);
int runContinueCommand(const std::vector<std::string>& args);
int runBenchCommand(const std::vector<std::string>& args);
int runEvalCommand(const std::vector<std::string>& args);
int runRenderCommand(const std::vector<std::string>& args);
int runExportCommand(const std::vector<std::string>& args);

}  // namespace mojo::app
