#include "engine/io/npy.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/io/text_parser.h"

namespace mojo::engine {
namespace {

constexpr std::int64_t kMaxElements = std::int64_t(1) << 40;

struct HeaderDict {
  std::string descr;
  bool fortran_order = false;
  bool has_descr = false, has_fortran = false, has_shape = false;
  std::vector<std::int64_t> shape;
};

// Parses the Python dict literal of a .npy header: {'descr': '<f8', 'fortran_order': False,
// 'shape': (3, 4), }. Keys may come in any order.
class HeaderParser {
 public:
  HeaderParser(std::string_view s, const std::string& name) : s_(s), name_(name) {}

  Expected<HeaderDict> parse() {
    HeaderDict dict;
    skipSpace();
    if (!consume('{')) return fail("expected '{' at the start of the header");
    for (;;) {
      skipSpace();
      if (consume('}')) break;
      std::string key;
      if (!parseString(&key)) return fail("expected a quoted key in the header");
      skipSpace();
      if (!consume(':')) return fail("expected ':' after key '" + key + "'");
      skipSpace();
      if (key == "descr") {
        if (peek() == '[') return fail("structured dtypes (descr is a list) are not supported");
        if (!parseString(&dict.descr)) return fail("expected a string for 'descr'");
        dict.has_descr = true;
      } else if (key == "fortran_order") {
        if (matchWord("True"))
          dict.fortran_order = true;
        else if (matchWord("False"))
          dict.fortran_order = false;
        else
          return fail("expected True or False for 'fortran_order'");
        dict.has_fortran = true;
      } else if (key == "shape") {
        if (!consume('(')) return fail("expected a tuple for 'shape'");
        for (;;) {
          skipSpace();
          if (consume(')')) break;
          std::size_t start = pos_;
          while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_;
          long dim = 0;
          if (start == pos_ || !parseLong(s_.substr(start, pos_ - start), &dim) || dim < 0) {
            return fail("expected a non-negative integer in 'shape'");
          }
          dict.shape.push_back(dim);
          skipSpace();
          if (consume(')')) break;
          if (!consume(',')) return fail("expected ',' or ')' in 'shape'");
        }
        dict.has_shape = true;
      } else {
        return fail("unexpected key '" + key + "' in the header");
      }
      skipSpace();
      if (consume('}')) break;
      if (!consume(',')) return fail("expected ',' or '}' in the header");
    }
    if (!dict.has_descr || !dict.has_fortran || !dict.has_shape) {
      return fail("the header lacks one of 'descr', 'fortran_order', 'shape'");
    }
    return dict;
  }

 private:
  Error fail(const std::string& what) const {
    return fileError(name_, 0, "malformed .npy header: " + what);
  }
  void skipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  bool consume(char c) {
    if (peek() != c) return false;
    ++pos_;
    return true;
  }
  bool matchWord(std::string_view w) {
    if (s_.substr(pos_, w.size()) != w) return false;
    pos_ += w.size();
    return true;
  }
  bool parseString(std::string* out) {
    char q = peek();
    if (q != '\'' && q != '"') return false;
    ++pos_;
    std::size_t start = pos_;
    while (pos_ < s_.size() && s_[pos_] != q) ++pos_;
    if (pos_ >= s_.size()) return false;
    *out = std::string(s_.substr(start, pos_ - start));
    ++pos_;
    return true;
  }
  std::string_view s_;
  const std::string& name_;
  std::size_t pos_ = 0;
};

bool hostIsLittleEndian() {
  std::uint16_t x = 1;
  unsigned char c;
  std::memcpy(&c, &x, 1);
  return c == 1;
}

struct DTypeInfo {
  DType dtype;
  std::size_t item_size;
  bool swap;  // byte order differs from the host's
};

Expected<DTypeInfo> parseDescr(const std::string& descr, const std::string& name) {
  auto bad = [&](const std::string& why) {
    return fileError(name, 0, "unsupported dtype '" + descr + "': " + why);
  };
  if (descr.size() < 2) return bad("too short");
  char order = descr[0];
  char kind = descr[1];
  if (order != '<' && order != '>' && order != '|' && order != '=') return bad("no byte order");
  if (kind == 'O')
    return bad("object arrays (pickled Python objects) cannot be read without Python");
  long n = 0;
  if (!parseLong(std::string_view(descr).substr(2), &n) || n <= 0 || n > (1 << 20)) {
    return bad("expected an item size after the kind");
  }
  bool little = order == '<' || (order == '=' && hostIsLittleEndian()) || order == '|';
  bool swap = little != hostIsLittleEndian();
  auto sized = [&](DType t, std::size_t size) -> Expected<DTypeInfo> {
    return DTypeInfo{t, size, swap && size > 1};
  };
  switch (kind) {
    case 'f':
      if (n == 8) return sized(DType::kFloat64, 8);
      if (n == 4) return sized(DType::kFloat32, 4);
      if (n == 2) return sized(DType::kFloat16, 2);
      return bad("float size must be 2, 4 or 8");
    case 'i':
      if (n == 8) return sized(DType::kInt64, 8);
      if (n == 4) return sized(DType::kInt32, 4);
      if (n == 2) return sized(DType::kInt16, 2);
      if (n == 1) return sized(DType::kInt8, 1);
      return bad("int size must be 1, 2, 4 or 8");
    case 'u':
      if (n == 8) return sized(DType::kUInt64, 8);
      if (n == 4) return sized(DType::kUInt32, 4);
      if (n == 2) return sized(DType::kUInt16, 2);
      if (n == 1) return sized(DType::kUInt8, 1);
      return bad("unsigned size must be 1, 2, 4 or 8");
    case 'b':
      if (n == 1) return sized(DType::kBool, 1);
      return bad("bool size must be 1");
    case 'U':
      return DTypeInfo{DType::kUnicode, static_cast<std::size_t>(n) * 4, swap};
    case 'S':
      return DTypeInfo{DType::kBytes, static_cast<std::size_t>(n), false};
    default:
      return bad("unknown kind '" + std::string(1, kind) + "'");
  }
}

double halfToDouble(std::uint16_t h) {
  int sign = (h >> 15) & 1, exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
  double v;
  if (exponent == 0)
    v = std::ldexp(mantissa, -24);
  else if (exponent == 31)
    v = mantissa ? std::numeric_limits<double>::quiet_NaN()
                 : std::numeric_limits<double>::infinity();
  else
    v = std::ldexp(mantissa + 1024, exponent - 25);
  return sign ? -v : v;
}

template <typename T>
T loadAs(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double elementAsDouble(const NpyArray& a, std::size_t i) {
  const char* p = a.data.data() + i * a.item_size;
  switch (a.dtype) {
    case DType::kFloat64:
      return loadAs<double>(p);
    case DType::kFloat32:
      return loadAs<float>(p);
    case DType::kFloat16:
      return halfToDouble(loadAs<std::uint16_t>(p));
    case DType::kInt64:
      return static_cast<double>(loadAs<std::int64_t>(p));
    case DType::kInt32:
      return loadAs<std::int32_t>(p);
    case DType::kInt16:
      return loadAs<std::int16_t>(p);
    case DType::kInt8:
      return loadAs<std::int8_t>(p);
    case DType::kUInt64:
      return static_cast<double>(loadAs<std::uint64_t>(p));
    case DType::kUInt32:
      return loadAs<std::uint32_t>(p);
    case DType::kUInt16:
      return loadAs<std::uint16_t>(p);
    case DType::kUInt8:
      return loadAs<std::uint8_t>(p);
    case DType::kBool:
      return *p ? 1.0 : 0.0;
    default:
      return 0.0;
  }
}

void appendUtf8(std::uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    *out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    *out += static_cast<char>(0xC0 | (cp >> 6));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    *out += static_cast<char>(0xE0 | (cp >> 12));
    *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x110000) {
    *out += static_cast<char>(0xF0 | (cp >> 18));
    *out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    *out += '?';
  }
}

}  // namespace

const char* dtypeName(DType dtype) {
  switch (dtype) {
    case DType::kFloat64:
      return "float64";
    case DType::kFloat32:
      return "float32";
    case DType::kFloat16:
      return "float16";
    case DType::kInt64:
      return "int64";
    case DType::kInt32:
      return "int32";
    case DType::kInt16:
      return "int16";
    case DType::kInt8:
      return "int8";
    case DType::kUInt64:
      return "uint64";
    case DType::kUInt32:
      return "uint32";
    case DType::kUInt16:
      return "uint16";
    case DType::kUInt8:
      return "uint8";
    case DType::kBool:
      return "bool";
    case DType::kUnicode:
      return "unicode";
    case DType::kBytes:
      return "bytes";
  }
  return "?";
}

std::size_t NpyArray::size() const {
  std::size_t n = 1;
  for (auto d : shape) n *= static_cast<std::size_t>(d);
  return n;
}

bool NpyArray::isNumeric() const { return !isString(); }

std::string NpyArray::shapeString() const {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

std::vector<double> NpyArray::toDoubles() const {
  std::vector<double> out;
  if (!isNumeric()) return out;
  std::size_t n = size();
  out.resize(n);
  if (n == 0) return out;
  if (dtype == DType::kFloat64) {
    std::memcpy(out.data(), data.data(), n * sizeof(double));
  } else {
    for (std::size_t i = 0; i < n; ++i) out[i] = elementAsDouble(*this, i);
  }
  return out;
}

std::vector<float> NpyArray::toFloats() const {
  std::vector<float> out;
  if (!isNumeric()) return out;
  std::size_t n = size();
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(elementAsDouble(*this, i));
  return out;
}

std::vector<std::int64_t> NpyArray::toInt64() const {
  std::vector<std::int64_t> out;
  if (!isNumeric()) return out;
  std::size_t n = size();
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const char* p = data.data() + i * item_size;
    switch (dtype) {
      case DType::kInt64:
        out[i] = loadAs<std::int64_t>(p);
        break;
      case DType::kUInt64:
        out[i] = static_cast<std::int64_t>(loadAs<std::uint64_t>(p));
        break;
      case DType::kUInt32:
        out[i] = loadAs<std::uint32_t>(p);
        break;
      default:
        out[i] = static_cast<std::int64_t>(elementAsDouble(*this, i));
    }
  }
  return out;
}

std::vector<std::string> NpyArray::toStrings() const {
  std::vector<std::string> out;
  if (!isString()) return out;
  std::size_t n = size();
  for (std::size_t i = 0; i < n; ++i) {
    const char* p = data.data() + i * item_size;
    std::string s;
    if (dtype == DType::kBytes) {
      std::size_t len = item_size;
      while (len > 0 && p[len - 1] == '\0') --len;
      s.assign(p, len);
    } else {
      for (std::size_t k = 0; k < item_size / 4; ++k) {
        std::uint32_t cp = loadAs<std::uint32_t>(p + 4 * k);
        if (cp == 0) break;
        appendUtf8(cp, &s);
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

Expected<NpyArray> parseNpy(const std::string& bytes, const std::string& name) {
  static const char kMagic[] = "\x93NUMPY";
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, 6) != 0) {
    return fileError(name, 0, "not a .npy array (the magic \\x93NUMPY is missing)");
  }
  int major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) return fileError(name, 0, "truncated .npy header");
    header_len = 0;
    for (int i = 0; i < 4; ++i) {
      header_len |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    }
    header_start = 12;
  } else {
    return fileError(name, 0,
                     "unsupported .npy version " + std::to_string(major) + " (expected 1, 2 or 3)");
  }
  if (header_start + header_len > bytes.size()) {
    return fileError(name, 0,
                     "truncated .npy header: it says " + std::to_string(header_len) +
                         " bytes, the file has " + std::to_string(bytes.size() - header_start));
  }
  std::string_view header(bytes.data() + header_start, header_len);
  MOJO_ASSIGN_OR_RETURN(HeaderDict dict, HeaderParser(header, name).parse());
  MOJO_ASSIGN_OR_RETURN(DTypeInfo info, parseDescr(dict.descr, name));

  NpyArray array;
  array.dtype = info.dtype;
  array.item_size = info.item_size;
  array.shape = dict.shape;
  std::int64_t count = 1;
  for (auto d : dict.shape) {
    if (d != 0 && count > kMaxElements / d) {
      return fileError(name, 0, "absurd shape " + array.shapeString() + " (over 2^40 elements)");
    }
    count *= d;
  }
  std::size_t payload = bytes.size() - header_start - header_len;
  if (static_cast<std::size_t>(count) > payload / std::max<std::size_t>(1, info.item_size) ||
      static_cast<std::size_t>(count) * info.item_size > payload) {
    return fileError(name, 0,
                     "truncated .npy data: shape " + array.shapeString() + " of " + dict.descr +
                         " needs " + std::to_string(count * info.item_size) +
                         " bytes, the file has " + std::to_string(payload));
  }
  std::size_t nbytes = static_cast<std::size_t>(count) * info.item_size;
  const char* src = bytes.data() + header_start + header_len;
  array.data.assign(src, src + nbytes);

  if (info.swap) {
    std::size_t unit = info.dtype == DType::kUnicode ? 4 : info.item_size;
    for (std::size_t off = 0; off + unit <= nbytes; off += unit) {
      std::reverse(array.data.begin() + off, array.data.begin() + off + unit);
    }
  }
  if (dict.fortran_order && array.shape.size() > 1 && count > 0) {
    // Column-major -> row-major: element with multi-index i sits at sum_k i_k * prod_{j<k} n_j.
    std::vector<char> c_order(nbytes);
    std::size_t dims = array.shape.size();
    std::vector<std::int64_t> index(dims, 0);
    std::vector<std::size_t> fstride(dims, 1);
    for (std::size_t k = 1; k < dims; ++k) fstride[k] = fstride[k - 1] * array.shape[k - 1];
    for (std::int64_t linear = 0; linear < count; ++linear) {
      std::size_t f = 0;
      for (std::size_t k = 0; k < dims; ++k) f += index[k] * fstride[k];
      std::memcpy(c_order.data() + linear * info.item_size, array.data.data() + f * info.item_size,
                  info.item_size);
      for (std::size_t k = dims; k-- > 0;) {  // advance the C-order multi-index
        if (++index[k] < array.shape[k]) break;
        index[k] = 0;
      }
    }
    array.data.swap(c_order);
  }
  return array;
}

std::string serializeNpy(const NpyArray& array) {
  std::string descr;
  switch (array.dtype) {
    case DType::kFloat64:
      descr = "<f8";
      break;
    case DType::kFloat32:
      descr = "<f4";
      break;
    case DType::kFloat16:
      descr = "<f2";
      break;
    case DType::kInt64:
      descr = "<i8";
      break;
    case DType::kInt32:
      descr = "<i4";
      break;
    case DType::kInt16:
      descr = "<i2";
      break;
    case DType::kInt8:
      descr = "|i1";
      break;
    case DType::kUInt64:
      descr = "<u8";
      break;
    case DType::kUInt32:
      descr = "<u4";
      break;
    case DType::kUInt16:
      descr = "<u2";
      break;
    case DType::kUInt8:
      descr = "|u1";
      break;
    case DType::kBool:
      descr = "|b1";
      break;
    case DType::kUnicode:
      descr = "<U" + std::to_string(array.item_size / 4);
      break;
    case DType::kBytes:
      descr = "|S" + std::to_string(array.item_size);
      break;
  }
  MOJO_CHECK(hostIsLittleEndian());
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + array.shapeString() + ", }";
  std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  out.append(array.data.data(), array.data.size());
  return out;
}

namespace {
template <typename T>
NpyArray makeArray(const std::vector<T>& values, std::vector<std::int64_t> shape, DType dtype) {
  NpyArray a;
  a.dtype = dtype;
  a.item_size = sizeof(T);
  a.shape = std::move(shape);
  MOJO_CHECK(a.size() == values.size());
  a.data.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(a.data.data(), values.data(), a.data.size());
  return a;
}
}  // namespace

NpyArray makeNpyArray(const std::vector<double>& v, std::vector<std::int64_t> shape) {
  return makeArray(v, std::move(shape), DType::kFloat64);
}
NpyArray makeNpyArray(const std::vector<float>& v, std::vector<std::int64_t> shape) {
  return makeArray(v, std::move(shape), DType::kFloat32);
}
NpyArray makeNpyArray(const std::vector<std::int64_t>& v, std::vector<std::int64_t> shape) {
  return makeArray(v, std::move(shape), DType::kInt64);
}
NpyArray makeNpyArray(const std::vector<std::int32_t>& v, std::vector<std::int64_t> shape) {
  return makeArray(v, std::move(shape), DType::kInt32);
}

NpyArray makeNpyString(const std::string& value) {
  std::vector<std::uint32_t> cps;
  for (unsigned char c : value) cps.push_back(c);  // ASCII/Latin-1 only for writing
  if (cps.empty()) cps.push_back(0);
  NpyArray a;
  a.dtype = DType::kUnicode;
  a.item_size = cps.size() * 4;
  a.data.resize(a.item_size);
  std::memcpy(a.data.data(), cps.data(), a.item_size);
  return a;
}

NpyArray makeNpyStrings(const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  NpyArray a;
  a.dtype = DType::kUnicode;
  a.item_size = width * 4;
  a.shape = {static_cast<std::int64_t>(values.size())};
  a.data.assign(values.size() * a.item_size, '\0');
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t k = 0; k < values[i].size(); ++k) {
      std::uint32_t cp = static_cast<unsigned char>(values[i][k]);
      std::memcpy(a.data.data() + i * a.item_size + 4 * k, &cp, 4);
    }
  }
  return a;
}

}  // namespace mojo::engine
