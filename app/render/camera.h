// An orbit camera around a target: yaw about the up axis (Y), pitch above the horizon, a distance,
// perspective or orthographic. World = body model frame (metres, Y up).
#pragma once

#include <array>
#include <string>

#include "engine/io/error.h"

namespace mojo::app {

struct Camera {
  std::array<float, 3> target = {0.0f, 0.9f, 0.0f};  // metres
  float yaw_degrees = 30.0f;    // 0: looking along -Z from +Z (the body's front faces +Z)
  float pitch_degrees = 12.0f;  // above the horizon, [-89, 89]
  float distance = 4.0f;        // metres from the target, > 0
  float fov_degrees = 40.0f;    // vertical field of view (perspective)
  bool orthographic = false;    // then the view is 2 * distance * tan(fov / 2) metres high
  // Lens shift in normalised device units (-1..1 spans the image): the target appears at
  // (shift_x, shift_y) instead of the centre, e.g. the centre of the part of the window that the
  // Studio's panels leave free. A property of the window, not of the view: not in toJson.
  float shift_x = 0, shift_y = 0;

  engine::Status validate() const;
  std::array<float, 3> eye() const;
  // Column-major 4x4 matrices (OpenGL convention).
  std::array<float, 16> view() const;
  std::array<float, 16> projection(float aspect) const;
  std::array<float, 16> viewProjection(float aspect) const;

  // Presets: front (+Z), side (+X, the body's left), top.
  static Camera front(const Camera& c);
  static Camera side(const Camera& c);
  static Camera top(const Camera& c);
  // Points the camera at a box (min, max corners) so that it fills the view.
  void frame(const std::array<float, 3>& lo, const std::array<float, 3>& hi, float aspect);

  std::string toJson() const;
  static engine::Expected<Camera> fromJson(const std::string& text);
};

}  // namespace mojo::app
