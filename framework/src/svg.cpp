#include <mavplan/svg.hpp>

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace mavplan {
namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  return buffer;
}

}  // namespace

std::string xmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

SvgDocument::SvgDocument(double width_px, double height_px) : width_px_(width_px), height_px_(height_px) {}

void SvgDocument::rect(double x, double y, double w, double h, const std::string& style) {
  body_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(w) + "\" height=\"" + num(h) +
           "\" " + style + "/>\n";
}

void SvgDocument::line(double x1, double y1, double x2, double y2, const std::string& style) {
  body_ += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" + num(y2) +
           "\" " + style + "/>\n";
}

void SvgDocument::polyline(const std::vector<std::pair<double, double>>& points, const std::string& style) {
  if (points.empty()) return;
  body_ += "<polyline points=\"";
  for (const auto& [x, y] : points) body_ += num(x) + "," + num(y) + " ";
  body_ += "\" " + style + "/>\n";
}

void SvgDocument::circle(double cx, double cy, double r, const std::string& style) {
  body_ += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" + num(r) + "\" " + style + "/>\n";
}

void SvgDocument::text(double x, double y, const std::string& text, const std::string& style,
                       const std::string& anchor) {
  body_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" text-anchor=\"" + anchor + "\" " + style + ">" +
           xmlEscape(text) + "</text>\n";
}

void SvgDocument::beginGroup(const std::string& attributes) {
  body_ += "<g " + attributes + ">\n";
  ++open_groups_;
}

void SvgDocument::endGroup() {
  if (open_groups_ == 0) throw std::logic_error("SvgDocument::endGroup without beginGroup");
  body_ += "</g>\n";
  --open_groups_;
}

std::string SvgDocument::str() const {
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
      num(width_px_) + "\" height=\"" + num(height_px_) + "\" viewBox=\"0 0 " + num(width_px_) + " " +
      num(height_px_) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out += body_;
  for (int i = 0; i < open_groups_; ++i) out += "</g>\n";
  out += "</svg>\n";
  return out;
}

void SvgDocument::save(const std::string& path) const {
  std::ofstream file(path);
  if (!file) throw std::runtime_error("cannot write " + path);
  file << str();
  if (!file) throw std::runtime_error("error writing " + path);
}

}  // namespace mavplan
