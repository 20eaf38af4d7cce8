// One registry of Studio commands drives the menus, the keyboard shortcuts, tooltips and the
// help window (studio-ux.md's keyboard map). Keys are GLFW key codes; Dear ImGui 1.86 predates
// its key API, so shortcuts come from GLFW key callbacks through dispatch().
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace mojo::app {

enum KeyMod : int { kModNone = 0, kModShift = 1, kModCtrl = 2, kModAlt = 4 };

struct Shortcut {
  int key = -1;  // GLFW_KEY_*; -1: none
  int mods = kModNone;
  bool operator==(const Shortcut& o) const { return key == o.key && mods == o.mods; }
};

struct StudioCommand {
  std::string id;     // "playback.toggle"
  std::string menu;   // "Playback"
  std::string label;  // "Play / pause"
  std::string help;
  std::vector<Shortcut> shortcuts;  // first = shown in menus
  std::function<void()> run;
  std::function<bool()> checked;  // toggles: current state (menus show a check mark)
  std::function<bool()> enabled;  // empty: always
  bool repeats = false;           // runs again on key auto-repeat while held (frame stepping only)
};

class CommandRegistry {
 public:
  void add(StudioCommand c);
  const std::vector<StudioCommand>& commands() const { return commands_; }
  const StudioCommand* find(const std::string& id) const;
  void setRepeats(const std::string& id, bool repeats);  // see StudioCommand::repeats
  bool run(const std::string& id) const;                 // false when unknown or disabled
  // Runs the command bound to (key, mods); true when one ran. An auto-repeat event (the key
  // held down) runs only commands marked `repeats`.
  bool dispatch(int key, int mods, bool auto_repeat = false) const;
  // Pairs of command ids that share a shortcut (must be empty; a test checks it).
  std::vector<std::pair<std::string, std::string>> conflicts() const;
  // "Ctrl+E", "Space", "Shift+Left"...
  static std::string shortcutText(const Shortcut& s);
  std::string shortcutText(const std::string& id) const;
  // The help text: every command by menu with its shortcuts and help.
  std::string helpText() const;
  std::vector<std::string> menus() const;  // in the order first added

 private:
  std::vector<StudioCommand> commands_;
};

}  // namespace mojo::app
