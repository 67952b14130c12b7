#pragma once
// A minimal SVG writer: the shared drawing surface for benchmark plots and flight pictures
// (SVG because it needs no library, is diffable text and every browser shows it). Coordinates
// are pixels, y down, as in SVG; callers map their own data to pixels.
#include <string>
#include <utility>
#include <vector>

namespace mavplan {

class SvgDocument {
 public:
  SvgDocument(double width_px, double height_px);

  // `style` is SVG presentation attributes, e.g. R"(fill="none" stroke="#1f77b4")".
  void rect(double x, double y, double w, double h, const std::string& style);
  void line(double x1, double y1, double x2, double y2, const std::string& style);
  void polyline(const std::vector<std::pair<double, double>>& points, const std::string& style);
  void circle(double cx, double cy, double r, const std::string& style);
  // `anchor`: start, middle or end. Text is XML-escaped.
  void text(double x, double y, const std::string& text, const std::string& style = "",
            const std::string& anchor = "start");
  // Opens a group (e.g. with a transform or a clip); close with endGroup().
  void beginGroup(const std::string& attributes);
  void endGroup();

  std::string str() const;
  // Writes the document; throws std::runtime_error naming the file on failure.
  void save(const std::string& path) const;

 private:
  double width_px_;
  double height_px_;
  std::string body_;
  int open_groups_ = 0;
};

std::string xmlEscape(const std::string& text);

}  // namespace mavplan
