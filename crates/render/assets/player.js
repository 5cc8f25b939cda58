// The choreo stick-figure player. Its data (figures, fitted camera, floor grid) comes from the
// JSON block beside it, written by choreo_render::html_player; the projection is the one of
// crates/render/src/camera.rs (`Camera::view`, `View::project_segment`), kept line for line.
(function () {
  "use strict";
  const root = document.currentScript.closest(".choreo-player");
  const data = JSON.parse(root.querySelector(".choreo-data").textContent);
  const canvas = root.querySelector(".choreo-canvas");
  const context = canvas.getContext("2d");
  const playButton = root.querySelector(".choreo-play");
  const slider = root.querySelector(".choreo-time");
  const counter = root.querySelector(".choreo-frame");
  const audio = root.querySelector("audio");
  const audioStart = data.audioStart;

  // Little-endian f32 values, as every browser's typed arrays are.
  function decodeFloats(base64) {
    const binary = atob(base64);
    const bytes = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }

  const figures = data.figures.map(function (figure) {
    return Object.assign({}, figure, { positions: decodeFloats(figure.positions) });
  });
  const grid = decodeFloats(data.grid);
  const fps = data.framesPerSecond;
  const frameCount = Math.max(1, Math.round(data.duration * fps));

  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }
  function normalize(a) { const l = Math.hypot(a[0], a[1], a[2]); return [a[0] / l, a[1] / l, a[2] / l]; }

  // Camera::view
  function view(seconds) {
    const camera = data.camera;
    const yaw = camera.secondsPerTurn > 0
      ? camera.yaw + 2 * Math.PI * (seconds / camera.secondsPerTurn)
      : camera.yaw;
    const towardsEye = [
      Math.sin(yaw) * Math.cos(camera.pitch),
      Math.sin(camera.pitch),
      Math.cos(yaw) * Math.cos(camera.pitch),
    ];
    const forward = [-towardsEye[0], -towardsEye[1], -towardsEye[2]];
    const right = normalize(cross(forward, [0, 1, 0]));
    const up = cross(right, forward);
    const t = camera.target;
    return {
      eye: [t[0] + towardsEye[0] * camera.distance, t[1] + towardsEye[1] * camera.distance,
        t[2] + towardsEye[2] * camera.distance],
      right: right, up: up, forward: forward,
      focal: data.height / 2 / Math.tan(camera.verticalFieldOfView / 2),
      near: camera.distance * 1e-3,
    };
  }

  function cameraSpace(v, p) {
    const offset = sub(p, v.eye);
    return [dot(offset, v.right), dot(offset, v.up), dot(offset, v.forward)];
  }

  function toPixels(v, c) {
    return [data.width / 2 + v.focal * c[0] / c[2], data.height / 2 - v.focal * c[1] / c[2]];
  }

  // View::project_segment: the segment's pixel ends, cut where it passes behind the camera.
  function projectSegment(v, pa, pb) {
    let a = cameraSpace(v, pa);
    let b = cameraSpace(v, pb);
    if (a[2] < v.near && b[2] < v.near) return null;
    function cut(behind, front) {
      const s = (v.near - behind[2]) / (front[2] - behind[2]);
      return [behind[0] + (front[0] - behind[0]) * s, behind[1] + (front[1] - behind[1]) * s,
        behind[2] + (front[2] - behind[2]) * s];
    }
    if (a[2] < v.near) a = cut(a, b);
    else if (b[2] < v.near) b = cut(b, a);
    return [toPixels(v, a), toPixels(v, b)];
  }

  function point(values, index) {
    return [values[3 * index], values[3 * index + 1], values[3 * index + 2]];
  }

  // Figure::frame_at
  function frameOf(figure, seconds) {
    const index = Math.floor(seconds * figure.framesPerSecond + 1e-6);
    return Math.min(Math.max(index, 0), figure.frames - 1);
  }

  function draw(seconds) {
    const v = view(seconds);
    context.fillStyle = data.background;
    context.fillRect(0, 0, data.width, data.height);
    context.lineCap = "round";
    context.lineJoin = "round";
    context.strokeStyle = data.gridColour;
    context.lineWidth = 1;
    context.beginPath();
    for (let line = 0; 6 * line < grid.length; line++) {
      const ends = projectSegment(v, point(grid, 2 * line), point(grid, 2 * line + 1));
      if (ends) { context.moveTo(ends[0][0], ends[0][1]); context.lineTo(ends[1][0], ends[1][1]); }
    }
    context.stroke();
    for (const figure of figures) {
      const first = frameOf(figure, seconds) * figure.points;
      const values = figure.positions.subarray(3 * first, 3 * (first + figure.points));
      context.strokeStyle = figure.colour;
      context.fillStyle = figure.colour;
      context.lineWidth = data.lineWidth;
      context.beginPath();
      figure.parents.forEach(function (parent, child) {
        if (parent === null) return;
        const ends = projectSegment(v, point(values, parent), point(values, child));
        if (ends) { context.moveTo(ends[0][0], ends[0][1]); context.lineTo(ends[1][0], ends[1][1]); }
      });
      context.stroke();
      context.beginPath();
      for (let p = 0; p < figure.points; p++) {
        const c = cameraSpace(v, point(values, p));
        if (c[2] < v.near) continue;
        const xy = toPixels(v, c);
        context.moveTo(xy[0] + data.lineWidth * 0.9, xy[1]);
        context.arc(xy[0], xy[1], data.lineWidth * 0.9, 0, 2 * Math.PI);
      }
      context.fill();
    }
  }

  // The clock: the audio's own time while it plays (so sound and picture stay together),
  // otherwise wall time since the (virtual) start.
  let playing = false;
  let time = 0;
  let clockStart = 0;
  function audioPlaying() { return audio && !audio.paused && !audio.ended; }
  function now() {
    if (!playing) return time;
    if (audioPlaying()) {
      const t = audio.currentTime - audioStart;
      clockStart = performance.now() - 1000 * t;
      return t;
    }
    return (performance.now() - clockStart) / 1000;
  }

  function show(seconds) {
    time = Math.min(Math.max(seconds, 0), data.duration);
    const frame = Math.min(frameCount - 1, Math.floor(time * fps + 1e-6));
    draw(time);
    slider.value = String(frame);
    counter.textContent = "frame " + (frame + 1) + " / " + frameCount + " \u00b7 " +
      time.toFixed(2) + " s";
  }

  function tick() {
    if (!playing) return;
    const t = now();
    if (t >= data.duration) { pause(); show(data.duration - 1 / fps); return; }
    show(t);
    requestAnimationFrame(tick);
  }

  function play() {
    if (time >= data.duration - 1 / fps) time = 0;
    playing = true;
    clockStart = performance.now() - 1000 * time;
    if (audio) {
      audio.currentTime = audioStart + time;
      // Where the browser refuses to play sound, the picture runs on the wall clock.
      const started = audio.play();
      if (started) started.catch(function () {});
    }
    playButton.textContent = "Pause";
    requestAnimationFrame(tick);
  }

  function pause() {
    time = now();
    playing = false;
    if (audio) audio.pause();
    playButton.textContent = "Play";
  }

  playButton.addEventListener("click", function () { if (playing) pause(); else play(); });
  slider.addEventListener("input", function () {
    const t = Number(slider.value) / fps;
    clockStart = performance.now() - 1000 * t;
    if (audio && playing) audio.currentTime = audioStart + t;
    show(t);
  });
  canvas.addEventListener("click", function () { if (playing) pause(); else play(); });

  // `#t=2.5` in the address opens the player at that time.
  const start = /(?:^#|&)t=([0-9.]+)/.exec(window.location.hash);
  show(start ? Number(start[1]) : 0);
})();
