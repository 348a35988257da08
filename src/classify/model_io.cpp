// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/classify/model_io.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace surfgrasp {
namespace {

constexpr std::string_view kMagic = "surfgrasp-mlp";
constexpr int kFormatVersion = 1;

// Whitespace-separated tokens with '#' comments, tracking the line of each token.
class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {}
  bool next(std::string_view& tok) {
    skip();
    if (pos_ >= text_.size()) return false;
    const std::size_t b = pos_;
    while (pos_ < text_.size() && !space(text_[pos_]) && text_[pos_] != '#') ++pos_;
    tok = text_.substr(b, pos_ - b);
    return true;
  }
  int line() const { return line_; }
  bool at_end() {
    skip();
    return pos_ >= text_.size();
  }

 private:
  static bool space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
  void skip() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') ++line_;
      if (c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
        continue;
      }
      if (!space(c)) break;
      ++pos_;
    }
  }
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

struct Parser {
  Tokens toks;
  std::string_view name;
  ModelResult err;

  bool fail(const std::string& why) {
    err.ok = false;
    err.message = std::string(name) + ":" + std::to_string(toks.line()) + ": " + why;
    return false;
  }
  bool word(std::string_view& w, std::string_view what) {
    if (!toks.next(w)) return fail("unexpected end of file, expected " + std::string(what));
    return true;
  }
  bool key(std::string_view want) {
    std::string_view w;
    if (!word(w, "'" + std::string(want) + "'")) return false;
    if (w != want) return fail("expected '" + std::string(want) + "', found '" + std::string(w) + "'");
    return true;
  }
  // One token as a T (from_chars: exact and locale-independent); `kind` names T in messages.
  template <class T>
  bool parse_token(T& v, std::string_view what, const char* kind) {
    std::string_view w;
    if (!word(w, what)) return false;
    const char* end = w.data() + w.size();
    const auto r = std::from_chars(w.data(), end, v);
    if (r.ec != std::errc() || r.ptr != end)
      return fail("'" + std::string(w) + "' is not " + kind + " (" + std::string(what) + ")");
    return true;
  }
  bool number(double& v, std::string_view what) {
    if (!parse_token(v, what, "a number")) return false;
    if (!std::isfinite(v)) return fail("non-finite value in " + std::string(what));
    return true;
  }
  bool integer(int& v, std::string_view what) { return parse_token(v, what, "an integer"); }
  /// Fail with `why` and hand back the error, for `return p.reject(...)`.
  ModelResult reject(const std::string& why) {
    fail(why);
    return err;
  }
  template <class Mat>
  bool floats(std::string_view k, Mat& m, int rows, int cols) {
    if (!key(k)) return false;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        double v;
        if (!number(v, k)) return false;
        const auto f = static_cast<float>(v);
        if (!std::isfinite(f)) return fail("value out of float range in " + std::string(k));
        m(r, c) = f;
      }
    return true;
  }
  bool positive(std::string_view k, double& v) {
    if (!key(k) || !number(v, k)) return false;
    if (!(v > 0.0)) return fail(std::string(k) + " must be positive");
    return true;
  }
};

// stdio, not iostreams: the core has no <iostream> family (STYLE.md, the firmware profile).
bool read_file(const std::string& path, std::string& out, std::string& why) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    why = std::string("cannot open (") + std::strerror(errno) + ")";
    return false;
  }
  out.clear();
  char buf[4096];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, got);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) {
    why = "read error";
    return false;
  }
  return true;
}

}  // namespace

ModelResult parse_model(std::string_view text, std::string_view name, MlpModel& out) {
  Parser p{Tokens(text), name, {}};
  MlpModel m;
  std::string_view w;
  int version = 0;
  if (!p.key(kMagic) || !p.integer(version, "format version")) return p.err;
  if (version != kFormatVersion)
    return p.reject("format version " + std::to_string(version) + " is not supported (this library reads " +
                  std::to_string(kFormatVersion) + ")");
  if (!p.key("descriptor") || !p.word(w, "a descriptor name")) return p.err;
  if (!parse_descriptor_kind(w, m.descriptor)) return p.reject("unknown descriptor '" + std::string(w) + "' (grsd or gpcsd)");
  if (!p.key("inputs") || !p.integer(m.inputs, "inputs")) return p.err;
  if (m.inputs != descriptor_size(m.descriptor))
    return p.reject("inputs " + std::to_string(m.inputs) + " does not match descriptor " + to_string(m.descriptor) + " (" +
                  std::to_string(descriptor_size(m.descriptor)) + ")");
  int hidden = 0;
  if (!p.key("hidden") || !p.integer(hidden, "hidden")) return p.err;
  if (hidden != kMlpHidden) return p.reject("hidden " + std::to_string(hidden) + " is not supported (this library has " + std::to_string(kMlpHidden) + ")");
  if (!p.key("classes")) return p.err;
  for (int c = 0; c < kPrimitiveClassCount; ++c) {
    if (!p.word(w, "a class name")) return p.err;
    if (w != to_string(static_cast<PrimitiveClass>(c)))
      return p.reject("class " + std::to_string(c) + " must be '" + to_string(static_cast<PrimitiveClass>(c)) + "', found '" + std::string(w) + "'");
  }
  if (!p.key("activation") || !p.word(w, "an activation")) return p.err;
  if (w != "tanh") return p.reject("activation '" + std::string(w) + "' is not supported (tanh)");
  if (!p.positive("voxel", m.settings.voxel) || !p.positive("radius", m.settings.radius) ||
      !p.positive("normals_radius", m.settings.normals_radius))
    return p.err;
  if (!p.key("rsd_method") || !p.word(w, "an RSD method")) return p.err;
  if (w == "exact") m.settings.rsd_method = RsdMethod::exact;
  else if (w == "pcl") m.settings.rsd_method = RsdMethod::pcl;
  else return p.reject("unknown rsd_method '" + std::string(w) + "' (exact or pcl)");
  RsdLabelRules& rr = m.settings.rsd_rules;
  PcLabelRules& pr = m.settings.pc_rules;
  if (!p.key("rsd_rules") || !p.number(rr.plane_min_radius, "rsd_rules") || !p.number(rr.cylinder_min_radius, "rsd_rules") ||
      !p.number(rr.noise_max_radius, "rsd_rules") || !p.number(rr.sphere_max_spread, "rsd_rules"))
    return p.err;
  if (!p.key("pc_rules") || !p.number(pr.plane_max_k1, "pc_rules") || !p.number(pr.noise_min_k2, "pc_rules") ||
      !p.number(pr.edge_min_k1, "pc_rules") || !p.number(pr.cylinder_max_ratio, "pc_rules") ||
      !p.number(pr.sphere_min_ratio, "pc_rules"))
    return p.err;
  auto mean = m.mean.head(m.inputs);
  auto inv_std = m.inv_std.head(m.inputs);
  if (!p.floats("mean", mean, m.inputs, 1) || !p.floats("inv_std", inv_std, m.inputs, 1)) return p.err;
  auto w1 = m.w1.leftCols(m.inputs);
  if (!p.floats("w1", w1, kMlpHidden, m.inputs) || !p.floats("b1", m.b1, kMlpHidden, 1) ||
      !p.floats("w2", m.w2, kPrimitiveClassCount, kMlpHidden) || !p.floats("b2", m.b2, kPrimitiveClassCount, 1))
    return p.err;
  if (!p.toks.at_end()) {
    p.toks.next(w);
    return p.reject("unexpected '" + std::string(w) + "' after the last field");
  }
  out = m;
  return p.err;
}

ModelResult load_model(const std::string& path, MlpModel& out) {
  std::string text, why;
  if (!read_file(path, text, why)) return ModelResult{false, path + ": " + why};
  return parse_model(text, path, out);
}

std::string format_model(const MlpModel& m) {
  std::string s;
  char buf[64];
  const auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, " %.9g", v);
    s += buf;
  };
  s += "# surfgrasp MLP: inputs -> 10 tanh -> 3 softmax (docs/classification.md)\n";
  s += std::string(kMagic) + " " + std::to_string(kFormatVersion) + "\n";
  s += "descriptor " + std::string(to_string(m.descriptor)) + "\n";
  s += "inputs " + std::to_string(m.inputs) + "\nhidden " + std::to_string(kMlpHidden) + "\n";
  s += "classes box cylinder sphere\nactivation tanh\n";
  s += "voxel"; num(m.settings.voxel); s += "\nradius"; num(m.settings.radius);
  s += "\nnormals_radius"; num(m.settings.normals_radius);
  s += std::string("\nrsd_method ") + (m.settings.rsd_method == RsdMethod::pcl ? "pcl" : "exact") + "\n";
  const RsdLabelRules& rr = m.settings.rsd_rules;
  const PcLabelRules& pr = m.settings.pc_rules;
  s += "# plane_min_radius cylinder_min_radius noise_max_radius sphere_max_spread (m)\nrsd_rules";
  for (const double v : {rr.plane_min_radius, rr.cylinder_min_radius, rr.noise_max_radius, rr.sphere_max_spread}) num(v);
  s += "\n# plane_max_k1 noise_min_k2 edge_min_k1 (1/m) cylinder_max_ratio sphere_min_ratio\npc_rules";
  for (const double v : {pr.plane_max_k1, pr.noise_min_k2, pr.edge_min_k1, pr.cylinder_max_ratio, pr.sphere_min_ratio}) num(v);
  s += "\n";
  s += "mean";
  for (int i = 0; i < m.inputs; ++i) num(m.mean(i));
  s += "\ninv_std";
  for (int i = 0; i < m.inputs; ++i) num(m.inv_std(i));
  s += "\nw1\n";
  for (int r = 0; r < kMlpHidden; ++r) {
    for (int c = 0; c < m.inputs; ++c) num(m.w1(r, c));
    s += "\n";
  }
  s += "b1";
  for (int r = 0; r < kMlpHidden; ++r) num(m.b1(r));
  s += "\nw2\n";
  for (int r = 0; r < kPrimitiveClassCount; ++r) {
    for (int c = 0; c < kMlpHidden; ++c) num(m.w2(r, c));
    s += "\n";
  }
  s += "b2";
  for (int r = 0; r < kPrimitiveClassCount; ++r) num(m.b2(r));
  s += "\n";
  return s;
}

ModelResult save_model(const std::string& path, const MlpModel& m) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return ModelResult{false, path + ": cannot open for writing (" + std::strerror(errno) + ")"};
  const std::string text = format_model(m);
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) return ModelResult{false, path + ": write error"};
  return ModelResult{};
}

}  // namespace surfgrasp

namespace surfgrasp {
namespace detail {
extern const std::string_view kBuiltinGrsdModel;
extern const std::string_view kBuiltinGpcsdModel;
}  // namespace detail

std::string_view builtin_model_text(DescriptorKind kind) {
  return kind == DescriptorKind::grsd ? detail::kBuiltinGrsdModel : detail::kBuiltinGpcsdModel;
}

const MlpModel& builtin_model(DescriptorKind kind) {
  // Parsed once; the texts are tested (tests/classify), so a failure is a broken build.
  static const auto parse = [](DescriptorKind k, const char* name) {
    MlpModel m;
    const ModelResult r = parse_model(builtin_model_text(k), name, m);
    if (!r) {
      std::fprintf(stderr, "surfgrasp: built-in model: %s\n", r.message.c_str());
      std::abort();
    }
    return m;
  };
  static const MlpModel grsd = parse(DescriptorKind::grsd, "<built-in grsd model>");
  static const MlpModel gpcsd = parse(DescriptorKind::gpcsd, "<built-in gpcsd model>");
  return kind == DescriptorKind::grsd ? grsd : gpcsd;
}

}  // namespace surfgrasp
