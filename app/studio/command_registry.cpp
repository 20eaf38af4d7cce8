#include "app/studio/command_registry.h"

#include <GLFW/glfw3.h>

#include <algorithm>

namespace mojo::app {

void CommandRegistry::add(StudioCommand c) { commands_.push_back(std::move(c)); }

const StudioCommand* CommandRegistry::find(const std::string& id) const {
  for (const auto& c : commands_)
    if (c.id == id) return &c;
  return nullptr;
}

bool CommandRegistry::run(const std::string& id) const {
  const StudioCommand* c = find(id);
  if (!c || !c->run || (c->enabled && !c->enabled())) return false;
  c->run();
  return true;
}

void CommandRegistry::setRepeats(const std::string& id, bool repeats) {
  for (auto& c : commands_)
    if (c.id == id) c.repeats = repeats;
}

bool CommandRegistry::dispatch(int key, int mods, bool auto_repeat) const {
  for (const auto& c : commands_) {
    for (const auto& s : c.shortcuts) {
      if (s.key == key && s.mods == mods) return (!auto_repeat || c.repeats) && run(c.id);
    }
  }
  return false;
}

std::vector<std::pair<std::string, std::string>> CommandRegistry::conflicts() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t a = 0; a < commands_.size(); ++a)
    for (std::size_t b = a + 1; b < commands_.size(); ++b)
      for (const auto& sa : commands_[a].shortcuts)
        for (const auto& sb : commands_[b].shortcuts)
          if (sa.key >= 0 && sa == sb) out.emplace_back(commands_[a].id, commands_[b].id);
  for (const auto& c : commands_)  // the same binding twice within one command
    for (std::size_t i = 0; i < c.shortcuts.size(); ++i)
      for (std::size_t j = i + 1; j < c.shortcuts.size(); ++j)
        if (c.shortcuts[i] == c.shortcuts[j]) out.emplace_back(c.id, c.id);
  return out;
}

std::string CommandRegistry::shortcutText(const Shortcut& s) {
  if (s.key < 0) return "";
  std::string t;
  if (s.mods & kModCtrl) t += "Ctrl+";
  if (s.mods & kModShift) t += "Shift+";
  if (s.mods & kModAlt) t += "Alt+";
  switch (s.key) {
    case GLFW_KEY_SPACE:
      return t + "Space";
    case GLFW_KEY_LEFT:
      return t + "Left";
    case GLFW_KEY_RIGHT:
      return t + "Right";
    case GLFW_KEY_UP:
      return t + "Up";
    case GLFW_KEY_DOWN:
      return t + "Down";
    case GLFW_KEY_HOME:
      return t + "Home";
    case GLFW_KEY_END:
      return t + "End";
    case GLFW_KEY_PAGE_UP:
      return t + "PageUp";
    case GLFW_KEY_PAGE_DOWN:
      return t + "PageDown";
    case GLFW_KEY_COMMA:
      return t + ",";
    case GLFW_KEY_PERIOD:
      return t + ".";
    case GLFW_KEY_MINUS:
      return t + "-";
    case GLFW_KEY_EQUAL:
      return t + "=";
    case GLFW_KEY_ENTER:
      return t + "Enter";
    case GLFW_KEY_TAB:
      return t + "Tab";
    case GLFW_KEY_ESCAPE:
      return t + "Esc";
    default:
      break;
  }
  if (s.key >= GLFW_KEY_KP_0 && s.key <= GLFW_KEY_KP_9)
    return t + "Keypad " + std::to_string(s.key - GLFW_KEY_KP_0);
  if (s.key >= GLFW_KEY_F1 && s.key <= GLFW_KEY_F12)
    return t + "F" + std::to_string(s.key - GLFW_KEY_F1 + 1);
  if ((s.key >= GLFW_KEY_A && s.key <= GLFW_KEY_Z) || (s.key >= GLFW_KEY_0 && s.key <= GLFW_KEY_9))
    return t + std::string(1, static_cast<char>(s.key));
  return t + "key " + std::to_string(s.key);
}

std::string CommandRegistry::shortcutText(const std::string& id) const {
  const StudioCommand* c = find(id);
  return c && !c->shortcuts.empty() ? shortcutText(c->shortcuts[0]) : "";
}

std::vector<std::string> CommandRegistry::menus() const {
  std::vector<std::string> m;
  for (const auto& c : commands_)
    if (std::find(m.begin(), m.end(), c.menu) == m.end()) m.push_back(c.menu);
  return m;
}

std::string CommandRegistry::helpText() const {
  std::string out;
  for (const auto& menu : menus()) {
    out += menu + "\n";
    for (const auto& c : commands_) {
      if (c.menu != menu) continue;
      std::string keys;
      for (const auto& s : c.shortcuts) keys += (keys.empty() ? "" : ", ") + shortcutText(s);
      std::string line = "  " + c.label;
      if (line.size() < 30) line.resize(30, ' ');
      if (keys.size() < 26) keys.resize(26, ' ');
      out += line + " " + keys + " " + c.help + "\n";
    }
  }
  return out;
}

}  // namespace mojo::app
