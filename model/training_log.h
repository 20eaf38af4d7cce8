// The training run's log: log.csv (one row per epoch, columns epoch, step, lr, then the others
// alphabetically) and loss.svg (the train_* and val_loss curves, log scale), both written
// atomically into the run folder. Torch-free.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace mojo::model {

// rows: one per epoch, column name -> value. Errors writing are ignored (the log is a report;
// the checkpoint holds the rows too).
void writeTrainingLog(const std::string& dir,
                      const std::vector<std::map<std::string, double>>& rows);

}  // namespace mojo::model
