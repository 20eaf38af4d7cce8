// NumPy .npy arrays: parsing (versions 1.0-3.0, little/big endian, C or Fortran order, numeric,
// bool, unicode and bytes dtypes) and writing (version 1.0, C order, little endian).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

enum class DType {
  kFloat64,
  kFloat32,
  kFloat16,
  kInt64,
  kInt32,
  kInt16,
  kInt8,
  kUInt64,
  kUInt32,
  kUInt16,
  kUInt8,
  kBool,
  kUnicode,  // '<U n': n UTF-32 code units per element
  kBytes,    // '|S n': n bytes per element, NUL padded
};

const char* dtypeName(DType dtype);

// An array held in C (row-major) order with native byte order, whatever the file had.
struct NpyArray {
  DType dtype = DType::kFloat64;
  std::size_t item_size = 8;        // bytes per element
  std::vector<std::int64_t> shape;  // () for a 0-d scalar
  std::vector<char> data;           // size() * item_size bytes

  std::size_t size() const;  // number of elements (1 for a 0-d array)
  bool isNumeric() const;
  bool isString() const { return dtype == DType::kUnicode || dtype == DType::kBytes; }
  std::string shapeString() const;  // "(3, 4)"

  // Numeric (and bool) elements converted to double; empty for string arrays.
  std::vector<double> toDoubles() const;
  std::vector<float> toFloats() const;
  std::vector<std::int64_t> toInt64() const;
  // String elements (UTF-32 -> UTF-8 for unicode, trailing NULs removed).
  std::vector<std::string> toStrings() const;
};

// Parses the bytes of one .npy file. `name` appears in error messages. Object arrays ('|O')
// and structured dtypes are reported as errors naming the dtype.
Expected<NpyArray> parseNpy(const std::string& bytes, const std::string& name);

// Serialises an array as .npy version 1.0.
std::string serializeNpy(const NpyArray& array);

// Convenience constructors for writing.
NpyArray makeNpyArray(const std::vector<double>& values, std::vector<std::int64_t> shape);
NpyArray makeNpyArray(const std::vector<float>& values, std::vector<std::int64_t> shape);
NpyArray makeNpyArray(const std::vector<std::int64_t>& values, std::vector<std::int64_t> shape);
NpyArray makeNpyArray(const std::vector<std::int32_t>& values, std::vector<std::int64_t> shape);
NpyArray makeNpyString(const std::string& value);                 // 0-d '<U n' array
NpyArray makeNpyStrings(const std::vector<std::string>& values);  // [n] '<U m' (ASCII)

}  // namespace mojo::engine
