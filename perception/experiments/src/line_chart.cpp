#include "line_chart.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace digfleet::experiments {

namespace {

const cv::Scalar kColours[] = {{180, 90, 20},  {40, 40, 200},  {40, 150, 40},
                               {160, 40, 160}, {20, 140, 200}, {120, 120, 120}};

std::string tick_label(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

}  // namespace

bool draw_line_chart(const std::vector<ChartSeries>& series, const ChartOptions& options,
                     const std::filesystem::path& file) {
  constexpr int kWidth = 720, kHeight = 420, kLeft = 60, kRight = 170, kTop = 30, kBottom = 50;
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> xs;
  for (const ChartSeries& s : series) xs.insert(xs.end(), s.x.begin(), s.x.end());
  if (xs.empty()) xs = {0, 1};
  auto axis = [&](double x) { return options.log_x ? std::log10(std::max(x, 1e-9)) : x; };
  const double lo = axis(*std::min_element(xs.begin(), xs.end()));
  double hi = axis(*std::max_element(xs.begin(), xs.end()));
  if (hi <= lo) hi = lo + 1;
  auto to_px = [&](double x, double y) {
    return cv::Point(
        kLeft + static_cast<int>((axis(x) - lo) / (hi - lo) * (kWidth - kLeft - kRight)),
        kHeight - kBottom - static_cast<int>(std::clamp(y, 0.0, 1.0) * (kHeight - kBottom - kTop)));
  };
  for (int a = 0; a <= 10; a += 2) {
    const int y = to_px(xs.front(), a / 10.0).y;
    cv::line(image, {kLeft, y}, {kWidth - kRight, y}, {225, 225, 225});
    cv::putText(image, std::to_string(a * 10) + "%", {8, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                {0, 0, 0});
  }
  std::vector<double> ticks = xs;
  std::sort(ticks.begin(), ticks.end());
  ticks.erase(std::unique(ticks.begin(), ticks.end()), ticks.end());
  for (const double t : ticks) {
    const cv::Point p = to_px(t, 0);
    cv::putText(image, tick_label(t), {p.x - 8, kHeight - kBottom + 18}, cv::FONT_HERSHEY_SIMPLEX,
                0.4, {0, 0, 0});
  }
  cv::line(image, {kLeft, kHeight - kBottom}, {kWidth - kRight, kHeight - kBottom}, {0, 0, 0});
  cv::line(image, {kLeft, kTop}, {kLeft, kHeight - kBottom}, {0, 0, 0});
  cv::putText(image, options.title, {kLeft, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
  cv::putText(image, options.x_label, {kLeft + 150, kHeight - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              {0, 0, 0});
  for (std::size_t k = 0; k < series.size(); ++k) {
    const ChartSeries& s = series[k];
    const cv::Scalar colour = kColours[k % std::size(kColours)];
    std::vector<cv::Point> points;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      points.push_back(to_px(s.x[i], s.y[i]));
      if (i < s.spread.size() && s.spread[i] > 0) {
        const cv::Point top = to_px(s.x[i], s.y[i] + s.spread[i]);
        const cv::Point bottom = to_px(s.x[i], s.y[i] - s.spread[i]);
        cv::line(image, top, bottom, colour, 1, cv::LINE_AA);
        cv::line(image, top - cv::Point(4, 0), top + cv::Point(4, 0), colour, 1, cv::LINE_AA);
        cv::line(image, bottom - cv::Point(4, 0), bottom + cv::Point(4, 0), colour, 1, cv::LINE_AA);
      }
    }
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      cv::line(image, points[i], points[i + 1], colour, 2, cv::LINE_AA);
    }
    for (const cv::Point& p : points) cv::circle(image, p, 4, colour, cv::FILLED, cv::LINE_AA);
    const int y = kTop + 16 + 20 * static_cast<int>(k);
    cv::line(image, {kWidth - kRight + 12, y - 4}, {kWidth - kRight + 32, y - 4}, colour, 2);
    cv::putText(image, s.name, {kWidth - kRight + 38, y}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                {0, 0, 0});
  }
  return cv::imwrite(file.string(), image);
}

}  // namespace digfleet::experiments
