// The interactive 3-D view of uvms.report.view3d: a canvas, line segments, no library.
//
// The figure this script sits in holds a <canvas>, the controls and a JSON <script> with the data
// (uvms.report.view3d.view_data): per frame the vehicle's box corners and the arm's points, the
// end effector's trace, the desired path and the current, all in the earth frame (NED: x north,
// y east, z down) in metres.
//
// Camera: a rotation from NED to the screen frame (right, down, into the screen), set by the
// azimuth (about z, from north) and the elevation (how far the view looks down). The screen frame
// is right-handed, like NED, so nothing is mirrored; depth (z) goes down on the screen whenever the
// view looks from the side. Orthographic by default; "perspective" divides by the distance.
// Drag to orbit, wheel to zoom; the slider picks a frame, "play" runs through them at the run's
// rate. After each drawing the figure's data-frame and data-segments attributes say what it drew.
(function () {
  "use strict";
  var figure = document.currentScript.parentElement;
  var canvas = figure.querySelector("canvas");
  var slider = figure.querySelector("input[type=range]");
  var clock = figure.querySelector("output");
  var play = figure.querySelector("[data-action=play]");
  var perspective = figure.querySelector("[data-action=perspective]");
  var data = JSON.parse(figure.querySelector("script[type='application/json']").textContent);
  var ctx = canvas.getContext("2d");
  var COLOURS = { box: "#555555", arm: "#0072B2", trace: "#D55E00", path: "#000000",
                  current: "#009E73", grid: "#E4E4E4", axes: "#888888" };
  var VIEWS = { iso: [-2.27, 0.44], top: [0.0, Math.PI / 2], side: [-Math.PI / 2, 0.0] };
  var view = { az: VIEWS.iso[0], el: VIEWS.iso[1], zoom: 1.0 };
  var frame = data.t.length - 1;
  var timer = null;
  var segments = 0;

  // Sharp lines on high-density screens: the canvas holds devicePixelRatio pixels per CSS pixel.
  var ratio = window.devicePixelRatio || 1;
  var W = canvas.width, H = canvas.height;
  canvas.style.width = W + "px";
  canvas.style.height = H + "px";
  canvas.width = Math.round(W * ratio);
  canvas.height = Math.round(H * ratio);
  ctx.scale(ratio, ratio);

  // NED point -> [screen x, screen y, depth] in CSS pixels.
  function project(p) {
    var ca = Math.cos(view.az), sa = Math.sin(view.az);
    var ce = Math.cos(view.el), se = Math.sin(view.el);
    var x = p[0] - data.mid[0], y = p[1] - data.mid[1], z = p[2] - data.mid[2];
    var f = [ce * ca, ce * sa, se];              // into the screen
    var r = [-sa, ca, 0.0];                      // screen right (horizontal)
    var d = [f[1] * r[2] - f[2] * r[1],          // screen down = f x r
             f[2] * r[0] - f[0] * r[2],
             f[0] * r[1] - f[1] * r[0]];
    var cx = r[0] * x + r[1] * y + r[2] * z;
    var cy = d[0] * x + d[1] * y + d[2] * z;
    var cz = f[0] * x + f[1] * y + f[2] * z;
    var scale = view.zoom * 0.3 * Math.min(W, H) / data.span;  // the whole cube fits at any angle
    if (perspective && perspective.checked) {
      var distance = 4.0 * data.span;
      scale *= distance / Math.max(distance + cz, 0.1 * data.span);
    }
    return [W / 2 + scale * cx, H / 2 + scale * cy, cz];
  }

  function polyline(points, colour, width, dashed) {
    if (!points || points.length < 2) { return; }
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.setLineDash(dashed ? [6, 4] : []);
    ctx.beginPath();
    for (var i = 0; i < points.length; i++) {
      var s = project(points[i]);
      if (i === 0) { ctx.moveTo(s[0], s[1]); } else { ctx.lineTo(s[0], s[1]); }
    }
    ctx.stroke();
    segments += points.length - 1;
  }

  function dots(points, colour, radius) {
    ctx.fillStyle = colour;
    for (var i = 0; i < points.length; i++) {
      var s = project(points[i]);
      ctx.beginPath();
      ctx.arc(s[0], s[1], radius, 0, 2 * Math.PI);
      ctx.fill();
    }
  }

  function label(p, text, colour) {
    var s = project(p);
    ctx.fillStyle = colour;
    ctx.fillText(text, s[0] + 4, s[1] - 4);
  }

  // A grid on the horizontal plane at the deepest point drawn (the "floor"), for depth cues.
  function floor() {
    var m = data.mid, h = data.span, z = m[2] + h, n = 8;
    for (var i = 0; i <= n; i++) {
      var a = -h + 2 * h * i / n;
      polyline([[m[0] + a, m[1] - h, z], [m[0] + a, m[1] + h, z]], COLOURS.grid, 1, false);
      polyline([[m[0] - h, m[1] + a, z], [m[0] + h, m[1] + a, z]], COLOURS.grid, 1, false);
    }
  }

  // The axes x (north), y (east), z (down) from the top south-west corner, 0.4 of the half-span.
  function triad() {
    var m = data.mid, h = data.span, o = [m[0] - h, m[1] - h, m[2] - h], l = 0.4 * h;
    var names = ["x N", "y E", "z D"];
    ctx.font = "12px sans-serif";
    for (var k = 0; k < 3; k++) {
      var e = o.slice();
      e[k] += l;
      polyline([o, e], COLOURS.axes, 1.5, false);
      label(e, names[k], COLOURS.axes);
    }
  }

  // The current as an arrow from the top north-west corner, its length a quarter of the span.
  function current() {
    var c = data.current, speed = Math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    var m = data.mid, h = data.span, o = [m[0] + h, m[1] - h, m[2] - h];
    ctx.font = "12px sans-serif";
    if (speed === 0) { label(o, "no current", COLOURS.current); return; }
    var k = 0.5 * h / speed, e = [o[0] + k * c[0], o[1] + k * c[1], o[2] + k * c[2]];
    polyline([o, e], COLOURS.current, 2, false);
    var a = project(o), b = project(e), ang = Math.atan2(b[1] - a[1], b[0] - a[0]);
    ctx.beginPath();
    ctx.moveTo(b[0], b[1]);
    ctx.lineTo(b[0] - 10 * Math.cos(ang - 0.4), b[1] - 10 * Math.sin(ang - 0.4));
    ctx.lineTo(b[0] - 10 * Math.cos(ang + 0.4), b[1] - 10 * Math.sin(ang + 0.4));
    ctx.closePath();
    ctx.fillStyle = COLOURS.current;
    ctx.fill();
    label(e, "current " + speed.toFixed(2) + " m/s", COLOURS.current);
  }

  function draw() {
    segments = 0;
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.fillStyle = "#FFFFFF";
    ctx.fillRect(0, 0, W, H);
    floor();
    triad();
    current();
    if (data.path) { polyline(data.path, COLOURS.path, 1.2, true); }
    polyline(data.trace.slice(0, frame + 1), COLOURS.trace, 1.6, false);
    var box = data.box[frame];
    for (var i = 0; i < data.edges.length; i++) {
      polyline([box[data.edges[i][0]], box[data.edges[i][1]]], COLOURS.box, 1.4, false);
    }
    polyline(data.arm[frame], COLOURS.arm, 3, false);
    dots(data.arm[frame], COLOURS.arm, 3);
    ctx.setLineDash([]);
    ctx.fillStyle = "#000000";
    ctx.font = "13px monospace";
    ctx.fillText("t = " + data.t[frame].toFixed(2) + " s", 10, 20);
    clock.textContent = "t = " + data.t[frame].toFixed(2) + " s";
    slider.value = String(frame);
    figure.setAttribute("data-frame", String(frame));
    figure.setAttribute("data-segments", String(segments));
  }

  function stop() {
    if (timer !== null) { clearInterval(timer); timer = null; }
    play.textContent = "play";
  }

  play.addEventListener("click", function () {
    if (timer !== null) { stop(); return; }
    if (frame >= data.t.length - 1) { frame = 0; }
    play.textContent = "pause";
    timer = setInterval(function () {
      if (frame >= data.t.length - 1) { stop(); return; }
      frame += 1;
      draw();
    }, 1000 / data.fps);
  });
  slider.addEventListener("input", function () { stop(); frame = Number(slider.value); draw(); });
  if (perspective) { perspective.addEventListener("change", draw); }
  figure.querySelectorAll("[data-view]").forEach(function (button) {
    button.addEventListener("click", function () {
      var v = VIEWS[button.getAttribute("data-view")];
      view.az = v[0];
      view.el = v[1];
      draw();
    });
  });

  // Orbit: horizontal drag turns about the vertical, vertical drag tilts (clamped to straight
  // down and straight up); the wheel zooms about the centre.
  var last = null;
  canvas.addEventListener("pointerdown", function (e) {
    last = [e.clientX, e.clientY];
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointermove", function (e) {
    if (last === null) { return; }
    view.az -= 0.01 * (e.clientX - last[0]);
    view.el = Math.max(-Math.PI / 2, Math.min(Math.PI / 2, view.el + 0.01 * (e.clientY - last[1])));
    last = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener("pointerup", function () { last = null; });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    view.zoom = Math.max(0.1, Math.min(20, view.zoom * Math.exp(-0.001 * e.deltaY)));
    draw();
  }, { passive: false });

  draw();
})();
