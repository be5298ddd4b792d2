#include "io/noise_file.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace tra {

namespace {

// A noise sample beyond one and a half turns is no model of a sensor's error (an angle is known to
// within a turn at least); larger values are a wrong file or wrong units.
constexpr double kMaxNoiseRad = 10.0;

[[noreturn]] void FileError(const std::string& path, long line, const std::string& rule) {
  throw std::invalid_argument("sensor.noise_file " + path + (line > 0 ? ":" + std::to_string(line) : "") + ": " + rule);
}

// Parses one decimal field; false unless all of it is a finite number. A
// blank field is not a number (strtod converts nothing); an underflow to a
// subnormal or zero is (the nearest double, as written by WriteNoiseFile),
// an overflow is not (strtod gives infinity).
bool ParseField(const std::string& text, double& value) {
  if (text.find_first_of("xX") != std::string::npos) return false;  // no hexadecimal forms
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) return false;
  while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
  return *end == '\0' && std::isfinite(value);
}

// Opens `path` for reading; a folder or a device is refused before anything
// is read (a device such as /dev/zero never ends).
std::ifstream OpenNoiseFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) FileError(path, 0, "cannot be opened for reading");
  if (S_ISDIR(st.st_mode)) FileError(path, 0, "is a folder, not a noise file");
  if (!S_ISREG(st.st_mode)) FileError(path, 0, "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) FileError(path, 0, "cannot be opened for reading");
  return in;
}

// The next line (without its LF or CRLF) into `line`, at most kMaxNoiseLine
// characters read into memory; false at the end.
bool NextLine(std::ifstream& in, const std::string& path, long line_no, std::string& line) {
  line.clear();
  std::streambuf* buf = in.rdbuf();
  int c = buf->sbumpc();
  if (c == std::char_traits<char>::eof()) return false;
  for (; c != std::char_traits<char>::eof() && c != '\n'; c = buf->sbumpc()) {
    if (line.size() == kMaxNoiseLine)
      FileError(path, line_no, "line longer than " + std::to_string(kMaxNoiseLine) + " characters (not a noise file?)");
    if (c == '\0') FileError(path, line_no, "holds a NUL byte (not a text file?)");
    line += static_cast<char>(c);
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

}  // namespace

std::vector<NoiseSample> ReadNoiseFile(const std::string& path, long min_rows) {
  std::ifstream in = OpenNoiseFile(path);
  std::vector<NoiseSample> out;
  std::string line;
  long line_no = 0;
  while (NextLine(in, path, line_no + 1, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line_no == 1 && line.find_first_of("0123456789") != 0 && line[0] != '-' && line[0] != '+') {
      std::string header = line;
      header.erase(std::remove_if(header.begin(), header.end(), [](char c) { return c == ' ' || c == '\t'; }),
                   header.end());
      if (header != "k,n_phi,n_rate") FileError(path, line_no, "header must be k,n_phi,n_rate, is '" + line + "'");
      continue;  // header
    }
    double fields[3];
    std::string texts[3];
    size_t start = 0;
    for (int i = 0; i < 3; ++i) {
      const size_t comma = line.find(',', start);
      const bool last = (i == 2);
      if (last != (comma == std::string::npos))
        FileError(path, line_no, "each row must have exactly 3 fields k,n_phi,n_rate");
      const std::string field = line.substr(start, last ? std::string::npos : comma - start);
      texts[i] = field;
      if (!ParseField(field, fields[i]))
        FileError(path, line_no, "field " + std::to_string(i + 1) + " '" + field + "' is not a finite number");
      start = comma + 1;
    }
    for (int i = 1; i < 3; ++i)
      if (std::fabs(fields[i]) > kMaxNoiseRad)
        FileError(path, line_no,
                  std::string(i == 1 ? "n_phi" : "n_rate") + " = " + texts[i] + " is no sensor noise: |n| must be <= " +
                      std::to_string(static_cast<int>(kMaxNoiseRad)) + " rad");
    if (fields[0] != static_cast<double>(out.size()))
      FileError(path, line_no, "k must count 0, 1, 2, ... in order; expected " + std::to_string(out.size()));
    out.push_back({fields[1], fields[2]});
  }
  if (in.bad()) FileError(path, line_no, "read error");
  if (static_cast<long>(out.size()) < min_rows)
    FileError(path, 0,
              "has " + std::to_string(out.size()) + " rows, the run needs " + std::to_string(min_rows) +
                  " (one per sample k = 0..N)");
  return out;
}

std::optional<std::vector<NoiseSample>> ReadRunNoise(const Params& params) {
  if (params.continuous() || params.sensor.noise_file.empty()) return std::nullopt;
  return ReadNoiseFile(params.sensor.noise_file, params.GridIntervals() + 1);
}

void WriteNoiseFile(const std::string& path, const std::vector<NoiseSample>& noise) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write noise file " + path);
  std::fputs("k,n_phi,n_rate\n", f);
  for (size_t k = 0; k < noise.size(); ++k) std::fprintf(f, "%zu,%.17g,%.17g\n", k, noise[k].n_phi, noise[k].n_rate);
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write noise file " + path);
}

}  // namespace tra
