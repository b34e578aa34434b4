#include "ban/plot/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "ban/error.hpp"
#include "ban/util/atomic_file.hpp"

namespace ban::plot {

namespace {

const char* kBlue = "#2b6cb0";
const char* kGreen = "#2ca02c";
const char* kGrey = "#888888";
const char* kPalette[] = {"#2b6cb0", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

// A "nice" tick step for a range.
double tick_step(double range, int target) {
  const double raw = range / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

}  // namespace

std::string skeleton_strip(const std::vector<StripRow>& rows, const StripOptions& options) {
  if (rows.empty()) throw ArgumentError("skeleton_strip: no rows");
  const Motion& ref = rows.front().motion;
  const std::size_t F = ref.frames(), J = ref.joints();
  if (F == 0) throw ArgumentError("skeleton_strip: the first row has no frames");
  for (const auto& r : rows) {
    if (r.motion.frames() != F || r.motion.joints() != J) throw ArgumentError("skeleton_strip: rows differ in size");
  }
  std::vector<std::size_t> frames = options.frames;
  if (frames.empty()) {
    const std::size_t n = std::max<std::size_t>(1, std::min(options.count, F));
    for (std::size_t k = 0; k < n; ++k) frames.push_back(n == 1 ? 0 : k * (F - 1) / (n - 1));
  }
  for (std::size_t f : frames)
    if (f >= F) throw ArgumentError("skeleton_strip: frame " + std::to_string(f) + " is out of range");
  // A common scale: the largest pose extent (about its root) over the shown frames of all rows.
  double extent = 1e-9, ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
  for (const auto& r : rows) {
    for (std::size_t f : frames) {
      const int root = 0;
      const bool has_root = r.motion.is_observed(f, root);
      const double cx = has_root ? r.motion.at(f, root, 0) : 0;
      for (std::size_t j = 0; j < J; ++j) {
        if (!r.motion.is_observed(f, j)) continue;
        extent = std::max(extent, std::abs(r.motion.at(f, j, 0) - cx));
        ymin = std::min(ymin, r.motion.at(f, j, 1));
        ymax = std::max(ymax, r.motion.at(f, j, 1));
      }
    }
  }
  if (!std::isfinite(ymin)) {
    ymin = 0;
    ymax = 1;
  }
  const double cell = options.cell, label_w = 130, top = options.title.empty() ? 10 : 34;
  const double scale = 0.85 * cell / std::max(2 * extent, ymax - ymin);
  const double width = label_w + cell * static_cast<double>(frames.size()) + 10;
  const double height = top + cell * static_cast<double>(rows.size()) + 24;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\"" << num(height)
    << "\" viewBox=\"0 0 " << num(width) << " " << num(height) << "\" font-family=\"sans-serif\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!options.title.empty()) s << "<text x=\"10\" y=\"22\" font-size=\"15\">" << esc(options.title) << "</text>\n";
  for (std::size_t c = 0; c < frames.size(); ++c) {
    s << "<text x=\"" << num(label_w + cell * (static_cast<double>(c) + 0.5)) << "\" y=\"" << num(height - 8)
      << "\" font-size=\"11\" fill=\"" << kGrey << "\" text-anchor=\"middle\">frame " << frames[c] << "</text>\n";
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const StripRow& row = rows[r];
    const double y0 = top + cell * static_cast<double>(r);
    s << "<text x=\"8\" y=\"" << num(y0 + cell / 2) << "\" font-size=\"13\">" << esc(row.label) << "</text>\n";
    for (std::size_t c = 0; c < frames.size(); ++c) {
      const std::size_t f = frames[c];
      const bool has_root = row.motion.is_observed(f, 0);
      const double cx = has_root ? row.motion.at(f, 0, 0) : 0;
      auto X = [&](std::size_t j) {
        return label_w + cell * (static_cast<double>(c) + 0.5) + scale * (row.motion.at(f, j, 0) - cx);
      };
      auto Y = [&](std::size_t j) { return y0 + cell * 0.925 - scale * (row.motion.at(f, j, 1) - ymin); };
      auto hl = [&](std::size_t j) { return !row.highlight.empty() && row.highlight[f * J + j]; };
      for (const auto& [p, ch] : row.motion.skeleton.bones()) {
        const auto pj = static_cast<std::size_t>(p), cj = static_cast<std::size_t>(ch);
        if (!row.motion.is_observed(f, pj) || !row.motion.is_observed(f, cj)) continue;
        s << "<line x1=\"" << num(X(pj)) << "\" y1=\"" << num(Y(pj)) << "\" x2=\"" << num(X(cj)) << "\" y2=\""
          << num(Y(cj)) << "\" stroke=\"" << (hl(pj) || hl(cj) ? kGreen : kBlue)
          << "\" stroke-width=\"2\" stroke-linecap=\"round\"/>\n";
      }
      for (std::size_t j = 0; j < J; ++j) {
        if (!row.motion.is_observed(f, j) || !hl(j)) continue;
        s << "<circle cx=\"" << num(X(j)) << "\" cy=\"" << num(Y(j)) << "\" r=\"3\" fill=\"" << kGreen << "\"/>\n";
      }
    }
  }
  s << "</svg>\n";
  return s.str();
}

std::string line_plot(const std::vector<Series>& series, const PlotOptions& o) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y1 = 0;
  for (const auto& sr : series) {
    if (sr.x.size() != sr.y.size()) throw ArgumentError("line_plot: x and y differ in length for '" + sr.label + "'");
    for (std::size_t i = 0; i < sr.x.size(); ++i) {
      if (!std::isfinite(sr.y[i])) continue;
      x0 = std::min(x0, sr.x[i]);
      x1 = std::max(x1, sr.x[i]);
      y1 = std::max(y1, sr.y[i]);
    }
  }
  if (!std::isfinite(x0)) {
    x0 = 0;
    x1 = 1;
  }
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= 0) y1 = 1;
  const double ystep = tick_step(y1, 5);
  y1 = std::ceil(y1 / ystep) * ystep;
  const double L = 60, R = 150, T = 40, B = 50, W = o.width, H = o.height;
  auto px = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  auto py = [&](double y) { return H - B - y / y1 * (H - T - B); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(W) << "\" height=\"" << num(H) << "\" viewBox=\"0 0 "
    << num(W) << " " << num(H)
    << "\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << num(W / 2) << "\" y=\"22\" font-size=\"15\" text-anchor=\"middle\">" << esc(o.title)
    << "</text>\n";
  for (double y = 0; y <= y1 + 1e-9; y += ystep) {
    s << "<line x1=\"" << num(L) << "\" y1=\"" << num(py(y)) << "\" x2=\"" << num(W - R) << "\" y2=\"" << num(py(y))
      << "\" stroke=\"#e0e0e0\"/>\n<text x=\"" << num(L - 6) << "\" y=\"" << num(py(y) + 4)
      << "\" font-size=\"11\" text-anchor=\"end\">" << num(y) << "</text>\n";
  }
  std::vector<double> xs;
  for (const auto& sr : series) xs.insert(xs.end(), sr.x.begin(), sr.x.end());
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  for (double x : xs) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    s << "<text x=\"" << num(px(x)) << "\" y=\"" << num(H - B + 16) << "\" font-size=\"11\" text-anchor=\"middle\">"
      << b << "</text>\n";
  }
  s << "<line x1=\"" << num(L) << "\" y1=\"" << num(H - B) << "\" x2=\"" << num(W - R) << "\" y2=\"" << num(H - B)
    << "\" stroke=\"black\"/>\n<line x1=\"" << num(L) << "\" y1=\"" << num(T) << "\" x2=\"" << num(L) << "\" y2=\""
    << num(H - B) << "\" stroke=\"black\"/>\n";
  s << "<text x=\"" << num((L + W - R) / 2) << "\" y=\"" << num(H - 12) << "\" font-size=\"12\" text-anchor=\"middle\">"
    << esc(o.x_label) << "</text>\n";
  s << "<text x=\"16\" y=\"" << num((T + H - B) / 2)
    << "\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 16 " << num((T + H - B) / 2) << ")\">"
    << esc(o.y_label) << "</text>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& sr = series[k];
    const char* colour = kPalette[k % (sizeof kPalette / sizeof *kPalette)];
    std::string pts;
    for (std::size_t i = 0; i < sr.x.size(); ++i) {
      if (!std::isfinite(sr.y[i])) continue;
      pts += num(px(sr.x[i])) + "," + num(py(sr.y[i])) + " ";
      s << "<circle cx=\"" << num(px(sr.x[i])) << "\" cy=\"" << num(py(sr.y[i])) << "\" r=\"3\" fill=\"" << colour
        << "\"/>\n";
    }
    s << "<polyline points=\"" << pts << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\"/>\n";
    const double ly = T + 10 + 18 * static_cast<double>(k);
    s << "<line x1=\"" << num(W - R + 12) << "\" y1=\"" << num(ly) << "\" x2=\"" << num(W - R + 32) << "\" y2=\""
      << num(ly) << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/>\n<text x=\"" << num(W - R + 38) << "\" y=\""
      << num(ly + 4) << "\" font-size=\"12\">" << esc(sr.label) << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

std::string write_svg(const std::string& path, const std::string& svg, bool png) {
  write_file_atomic(path, svg);
  if (!png) return {};
  if (std::system("command -v rsvg-convert >/dev/null 2>&1") != 0) return {};
  std::string out = path;
  if (out.size() > 4 && out.compare(out.size() - 4, 4, ".svg") == 0) out.resize(out.size() - 4);
  out += ".png";
  const std::string cmd = "rsvg-convert -b white -o '" + out + "' '" + path + "' 2>/dev/null";
  if (path.find('\'') != std::string::npos || std::system(cmd.c_str()) != 0) return {};
  return out;
}

}  // namespace ban::plot
