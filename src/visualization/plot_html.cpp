// The self-contained HTML page of a plot: the data as JSON and a small script
// drawing on a canvas. It restores what vis's mouse buttons gave (10.21.3):
// drag a rectangle to zoom, double-click (or the button) to go back, and the
// values of every parameter at the nearest point shown on hover.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "flaps/visualization/plot.h"

namespace flaps::visualization {

namespace {

// JSON string; "<" is escaped so no text can close the <script> element.
std::string jstr(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      case '<': o += "\\u003c"; break;
      case '>': o += "\\u003e"; break;
      case '&': o += "\\u0026"; break;
      default:
        if (c < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += static_cast<char>(c);
        }
    }
  }
  return o + "\"";
}

// Numbers with 17 significant digits (exact); non-finite values become null.
std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string hex(const Rgb& c) {
  auto k = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", k(c.r), k(c.g), k(c.b));
  return b;
}

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

const char* kScript = R"JS(
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("flaps-data").textContent);
  var cv = document.getElementById("plot"), ctx = cv.getContext("2d");
  var tip = document.getElementById("tip");
  var W = cv.width, H = cv.height;
  var M = { l: 80, r: 20, t: D.title ? 40 : 16, b: 56 };
  var stack = [];
  var view = { x0: D.x.lo, x1: D.x.hi, y0: D.y.lo, y1: D.y.hi };
  function fw(v, log) { return log ? Math.log(v) / Math.LN10 : v; }
  function ok(v, log) { return v !== null && isFinite(v) && (!log || v > 0); }
  function legendWidth() {
    ctx.font = "13px sans-serif";
    var w = 0;
    D.series.forEach(function (s) { w = Math.max(w, ctx.measureText(s.label).width); });
    return D.series.length ? w + 56 : 0;
  }
  var LW = legendWidth();
  function area() { return { l: M.l, t: M.t, w: W - M.l - M.r - LW, h: H - M.t - M.b }; }
  function X(v) { var a = area(); return a.l + (fw(v, D.x.log) - fw(view.x0, D.x.log)) / (fw(view.x1, D.x.log) - fw(view.x0, D.x.log)) * a.w; }
  function Y(v) { var a = area(); return a.t + a.h - (fw(v, D.y.log) - fw(view.y0, D.y.log)) / (fw(view.y1, D.y.log) - fw(view.y0, D.y.log)) * a.h; }
  function invX(p) { var a = area(), lo = fw(view.x0, D.x.log), hi = fw(view.x1, D.x.log), u = lo + (p - a.l) / a.w * (hi - lo); return D.x.log ? Math.pow(10, u) : u; }
  function invY(p) { var a = area(), lo = fw(view.y0, D.y.log), hi = fw(view.y1, D.y.log), u = lo + (a.t + a.h - p) / a.h * (hi - lo); return D.y.log ? Math.pow(10, u) : u; }
  function label(v, step) {
    if (Math.abs(v) < Math.abs(step) * 1e-9) v = 0;
    var m = Math.max(Math.abs(v), Math.abs(step));
    if (v !== 0 && (m >= 1e6 || m < 1e-4)) return v.toExponential(Math.max(0, Math.min(15, Math.floor(Math.log10(m)) - Math.floor(Math.log10(step) + 1e-9))));
    return v.toFixed(Math.max(0, Math.min(15, -Math.floor(Math.log10(step) + 1e-9))));
  }
  function ticks(lo, hi, log) {
    var out = [];
    if (log) {
      var e0 = Math.floor(Math.log10(lo)), e1 = Math.ceil(Math.log10(hi)), sub = (e1 - e0) < 3;
      for (var k = e0; k <= e1; ++k) [1, 2, 5].forEach(function (m) {
        var v = m * Math.pow(10, k);
        if ((m === 1 || sub) && v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) out.push([v, label(v, v)]);
      });
      return out;
    }
    var raw = (hi - lo) / 6, p = Math.pow(10, Math.floor(Math.log10(raw))), step = 10 * p;
    [1, 2, 5].some(function (m) { if (m * p >= raw * (1 - 1e-9)) { step = m * p; return true; } return false; });
    for (var i = Math.ceil(lo / step - 1e-9); i * step <= hi + step * 1e-9 && out.length < 1000; ++i) out.push([i * step, label(i * step, step)]);
    return out;
  }
  function draw() {
    var a = area();
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    ctx.font = "13px sans-serif";
    var xt = ticks(view.x0, view.x1, D.x.log), yt = ticks(view.y0, view.y1, D.y.log);
    ctx.strokeStyle = "#e0e0e0"; ctx.lineWidth = 1; ctx.beginPath();
    xt.forEach(function (t) { var x = Math.round(X(t[0])) + 0.5; ctx.moveTo(x, a.t); ctx.lineTo(x, a.t + a.h); });
    yt.forEach(function (t) { var y = Math.round(Y(t[0])) + 0.5; ctx.moveTo(a.l, y); ctx.lineTo(a.l + a.w, y); });
    ctx.stroke();
    ctx.save(); ctx.beginPath(); ctx.rect(a.l, a.t, a.w, a.h); ctx.clip();
    D.series.forEach(function (s) {
      ctx.strokeStyle = s.color; ctx.fillStyle = s.color; ctx.lineWidth = 1.6; ctx.beginPath();
      var pen = false;
      for (var i = 0; i < s.x.length; ++i) {
        if (!ok(s.x[i], D.x.log) || !ok(s.y[i], D.y.log)) { pen = false; continue; }
        if (pen) ctx.lineTo(X(s.x[i]), Y(s.y[i])); else ctx.moveTo(X(s.x[i]), Y(s.y[i]));
        pen = true;
      }
      ctx.stroke();
      for (i = 0; i < s.x.length; ++i) {
        if (!ok(s.x[i], D.x.log) || !ok(s.y[i], D.y.log)) continue;
        var px = X(s.x[i]), py = Y(s.y[i]);
        if (s.target.indexOf(i) >= 0) {
          ctx.beginPath(); ctx.moveTo(px, py - 6.5); ctx.lineTo(px + 6.5, py); ctx.lineTo(px, py + 6.5); ctx.lineTo(px - 6.5, py); ctx.closePath();
          ctx.fill(); ctx.strokeStyle = "#000"; ctx.lineWidth = 1.2; ctx.stroke(); ctx.strokeStyle = s.color;
        } else if (D.markers) { ctx.beginPath(); ctx.arc(px, py, 2.2, 0, 2 * Math.PI); ctx.fill(); }
      }
    });
    ctx.restore();
    ctx.strokeStyle = "#000"; ctx.fillStyle = "#000"; ctx.lineWidth = 1;
    ctx.strokeRect(Math.round(a.l) + 0.5, Math.round(a.t) + 0.5, Math.round(a.w), Math.round(a.h));
    ctx.textAlign = "center"; ctx.textBaseline = "top";
    xt.forEach(function (t) { ctx.fillText(t[1], X(t[0]), a.t + a.h + 6); });
    ctx.textAlign = "right"; ctx.textBaseline = "middle";
    yt.forEach(function (t) { ctx.fillText(t[1], a.l - 6, Y(t[0])); });
    ctx.textAlign = "center"; ctx.textBaseline = "top";
    ctx.fillText(D.x.label, a.l + a.w / 2, a.t + a.h + 28);
    ctx.save(); ctx.translate(12, a.t + a.h / 2); ctx.rotate(-Math.PI / 2); ctx.fillText(D.y.label, 0, 0); ctx.restore();
    if (D.title) { ctx.font = "15px sans-serif"; ctx.fillText(D.title, a.l + a.w / 2, 14); ctx.font = "13px sans-serif"; }
    ctx.textAlign = "left"; ctx.textBaseline = "middle";
    D.series.forEach(function (s, k) {
      var x = a.l + a.w + 16, y = a.t + 8 + 17 * k;
      ctx.strokeStyle = s.color; ctx.lineWidth = 2.5; ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + 24, y); ctx.stroke();
      ctx.fillStyle = "#000"; ctx.fillText(s.label, x + 30, y);
    });
  }
  function nearest(mx, my) {
    var best = null, bd = 400;  // within 20 pixels
    D.series.forEach(function (s, k) {
      for (var i = 0; i < s.x.length; ++i) {
        if (!ok(s.x[i], D.x.log) || !ok(s.y[i], D.y.log)) continue;
        var dx = X(s.x[i]) - mx, dy = Y(s.y[i]) - my, d = dx * dx + dy * dy;
        if (d < bd) { bd = d; best = [k, i]; }
      }
    });
    return best;
  }
  function fmt(v) { return v === null ? "-" : Number(v).toPrecision(6); }
  var drag = null;
  function pos(e) { var r = cv.getBoundingClientRect(); return [(e.clientX - r.left) * W / r.width, (e.clientY - r.top) * H / r.height]; }
  cv.addEventListener("mousedown", function (e) { if (e.button === 0) drag = pos(e); });
  cv.addEventListener("mousemove", function (e) {
    var p = pos(e);
    if (drag) {
      draw(); ctx.strokeStyle = "#444"; ctx.setLineDash([4, 3]);
      ctx.strokeRect(drag[0], drag[1], p[0] - drag[0], p[1] - drag[1]); ctx.setLineDash([]);
      return;
    }
    var n = nearest(p[0], p[1]);
    if (!n) { tip.style.display = "none"; return; }
    var s = D.series[n[0]], i = n[1], rows = "<b>" + s.label.replace(/</g, "&lt;") + "</b>, point " + (i + 1);
    if (s.columns.length) s.columns.forEach(function (c, j) { rows += "<br>" + c.replace(/</g, "&lt;") + " = " + fmt(s.values[i][j]); });
    else rows += "<br>x = " + fmt(s.x[i]) + "<br>y = " + fmt(s.y[i]);
    tip.innerHTML = rows; tip.style.display = "block";
    tip.style.left = (e.pageX + 14) + "px"; tip.style.top = (e.pageY + 10) + "px";
  });
  window.addEventListener("mouseup", function (e) {
    if (!drag) return;
    var p = pos(e), d = drag; drag = null;
    if (Math.abs(p[0] - d[0]) > 4 && Math.abs(p[1] - d[1]) > 4) {
      stack.push(view);
      var xa = invX(Math.min(d[0], p[0])), xb = invX(Math.max(d[0], p[0]));
      var ya = invY(Math.max(d[1], p[1])), yb = invY(Math.min(d[1], p[1]));
      view = { x0: xa, x1: xb, y0: ya, y1: yb };
    }
    draw();
  });
  function back() { if (stack.length) view = stack.pop(); draw(); }
  cv.addEventListener("dblclick", back);
  document.getElementById("unzoom").addEventListener("click", back);
  cv.addEventListener("mouseleave", function () { tip.style.display = "none"; });
  draw();
})();
)JS";

}  // namespace

std::string plotHtml(const Plot& plot) {
  const Frame f = layout(plot);  // same ranges as the static formats
  std::ostringstream js;
  js << "{\"title\":" << jstr(plot.title) << ",\"markers\":" << (plot.markers ? "true" : "false")
     << ",\"x\":{\"label\":" << jstr(plot.x.label) << ",\"log\":" << (plot.x.log ? "true" : "false")
     << ",\"lo\":" << jnum(f.xt.lo) << ",\"hi\":" << jnum(f.xt.hi) << "}"
     << ",\"y\":{\"label\":" << jstr(plot.y.label) << ",\"log\":" << (plot.y.log ? "true" : "false")
     << ",\"lo\":" << jnum(f.yt.lo) << ",\"hi\":" << jnum(f.yt.hi) << "}"
     << ",\"series\":[";
  for (size_t k = 0; k < plot.series.size(); ++k) {
    const Series& s = plot.series[k];
    const size_t n = std::min(s.x.size(), s.y.size());
    js << (k ? "," : "") << "\n{\"label\":" << jstr(s.label)
       << ",\"color\":\"" << hex(s.color.value_or(curveColor(static_cast<int>(k)))) << "\",\"x\":[";
    for (size_t i = 0; i < n; ++i) js << (i ? "," : "") << jnum(s.x[i]);
    js << "],\"y\":[";
    for (size_t i = 0; i < n; ++i) js << (i ? "," : "") << jnum(s.y[i]);
    js << "],\"target\":[";
    bool first = true;
    for (size_t i = 0; i < n && i < s.target.size(); ++i)
      if (s.target[i]) { js << (first ? "" : ",") << i; first = false; }
    js << "],\"columns\":[";
    const bool haveValues = !s.columns.empty() &&
                            s.values.cols() == static_cast<Eigen::Index>(s.columns.size()) &&
                            s.values.rows() == static_cast<Eigen::Index>(n);
    if (haveValues)
      for (size_t j = 0; j < s.columns.size(); ++j) js << (j ? "," : "") << jstr(s.columns[j]);
    js << "],\"values\":[";
    if (haveValues)
      for (Eigen::Index i = 0; i < s.values.rows(); ++i) {
        js << (i ? "," : "") << "[";
        for (Eigen::Index j = 0; j < s.values.cols(); ++j) js << (j ? "," : "") << jnum(s.values(i, j));
        js << "]";
      }
    js << "]}";
  }
  js << "]}";

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>"
    << htmlEscape(plot.title.empty() ? "Flaps plot" : plot.title) << "</title>\n"
    << "<style>body{font-family:sans-serif;margin:12px}canvas{border:1px solid #ccc;max-width:100%}"
       "#tip{position:absolute;display:none;background:#fffff0;border:1px solid #888;padding:4px 6px;"
       "font-size:12px;pointer-events:none;white-space:nowrap}</style>\n</head>\n<body>\n"
    << "<div><button id=\"unzoom\">unzoom</button> drag to zoom, double-click to go back, "
       "hover for the values at the nearest point</div>\n"
    << "<canvas id=\"plot\" width=\"" << plot.width << "\" height=\"" << plot.height << "\"></canvas>\n"
    << "<div id=\"tip\"></div>\n"
    << "<script type=\"application/json\" id=\"flaps-data\">" << js.str() << "</script>\n"
    << "<script>" << kScript << "</script>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace flaps::visualization
