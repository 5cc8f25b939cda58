// The choreo dance player. Its data (figures, the body measured around them, the fitted camera
// and its path, floor grid, shading) comes from the JSON block beside it, written by
// choreo_render::html_player. The projection is the one of crates/render/src/camera.rs
// (`CameraPath::at`, `Camera::view`, `View::project_segment`) and the drawing the one of
// crates/render/src/draw.rs (`FrameRenderer::plan`, `render_into`), kept step for step.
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
  const cameraTargets = decodeFloats(data.cameraTargets);
  const floors = decodeFloats(data.floors);
  const shading = data.shading;
  const fps = data.framesPerSecond;
  const frameCount = Math.max(1, Math.round(data.duration * fps));

  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }
  function normalize(a) { const l = Math.hypot(a[0], a[1], a[2]); return [a[0] / l, a[1] / l, a[2] / l]; }

  // A live page's camera target and floor, set from each frame as it arrives (see `live`).
  let liveTarget = null;
  let liveFloor = null;

  // CameraPath::at: the target moves linearly between the per-frame targets.
  function cameraAt(seconds) {
    if (liveTarget) return Object.assign({}, data.camera, { target: liveTarget });
    const count = cameraTargets.length / 3;
    if (count === 0) return data.camera;
    const last = count - 1;
    const place = Math.min(Math.max(seconds * data.cameraFramesPerSecond, 0), last);
    const index = Math.min(Math.floor(place), last);
    const next = Math.min(index + 1, last);
    const t = place - index;
    const target = [0, 1, 2].map(function (k) {
      const a = cameraTargets[3 * index + k];
      return a + (cameraTargets[3 * next + k] - a) * t;
    });
    return Object.assign({}, data.camera, { target: target });
  }

  // FrameRenderer::floor_at
  function floorAt(seconds) {
    if (liveFloor !== null) return liveFloor;
    const last = floors.length - 1;
    const place = Math.min(Math.max(seconds * data.cameraFramesPerSecond, 0), last);
    const index = Math.min(Math.floor(place), last);
    const next = Math.min(index + 1, last);
    return floors[index] + (floors[next] - floors[index]) * (place - index);
  }

  // Camera::view
  function view(seconds) {
    const camera = cameraAt(seconds);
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

  function project(v, p) {
    const c = cameraSpace(v, p);
    return c[2] >= v.near ? toPixels(v, c) : null;
  }

  // Body::horizontal_box, Body::shadow and draw.rs `shadow_of`.
  function shadowOf(v, figure, values, floor) {
    if (figure.framed.length === 0) return null;
    let low = [Infinity, Infinity];
    let high = [-Infinity, -Infinity];
    for (const p of figure.framed) {
      const x = values[3 * p];
      const z = values[3 * p + 2];
      low = [Math.min(low[0], x), Math.min(low[1], z)];
      high = [Math.max(high[0], x), Math.max(high[1], z)];
    }
    const half = Math.max((high[0] - low[0]) / 2, (high[1] - low[1]) / 2);
    const radius = Math.max(half + shading.shadowMargin * figure.size, shading.shadowLeast * figure.size);
    const centre = [(low[0] + high[0]) / 2, floor, (low[1] + high[1]) / 2];
    const across = [v.right[0] * radius, v.right[1] * radius, v.right[2] * radius];
    const flat = Math.hypot(v.forward[0], v.forward[2]);
    const along = flat > 0 ? [v.forward[0] / flat * radius, 0, v.forward[2] / flat * radius] : [0, 0, 0];
    const left = project(v, sub(centre, across));
    const right = project(v, [centre[0] + across[0], centre[1] + across[1], centre[2] + across[2]]);
    const near = project(v, sub(centre, along));
    const far = project(v, [centre[0] + along[0], centre[1] + along[1], centre[2] + along[2]]);
    if (!left || !right || !near || !far) return null;
    const radii = [Math.abs(right[0] - left[0]) / 2, Math.abs(near[1] - far[1]) / 2];
    if (!(radii[0] > 0.1 && radii[1] > 0.1)) return null;
    return {
      centre: [(left[0] + right[0]) / 2, (near[1] + far[1]) / 2],
      radii: [radii[0], Math.max(radii[1], 0.5)],
    };
  }

  // draw.rs `arc`
  function arc(centre, radius, u, n, from, to, ends) {
    const sweep = to - from;
    const pieces = Math.min(Math.max(Math.ceil(Math.abs(sweep) * radius / 3), 4), 64);
    const count = ends ? pieces + 1 : pieces;
    const corners = [];
    for (let k = 0; k < count; k++) {
      const angle = from + sweep * k / pieces;
      const cos = Math.cos(angle);
      const sin = Math.sin(angle);
      corners.push([centre[0] + radius * (cos * u[0] + sin * n[0]),
        centre[1] + radius * (cos * u[1] + sin * n[1])]);
    }
    return corners;
  }

  // draw.rs `capsule_outline`
  function capsuleOutline(a, ra, b, rb) {
    const dx = b[0] - a[0];
    const dy = b[1] - a[1];
    const length = Math.hypot(dx, dy);
    if (length <= Math.abs(ra - rb) + 1e-3) {
      return ra >= rb ? arc(a, ra, [1, 0], [0, 1], 0, -2 * Math.PI, false)
        : arc(b, rb, [1, 0], [0, 1], 0, -2 * Math.PI, false);
    }
    const u = [dx / length, dy / length];
    const n = [-u[1], u[0]];
    const lean = Math.asin(Math.min(Math.max((ra - rb) / length, -1), 1));
    const side = Math.PI / 2 + lean;
    return arc(b, rb, u, n, side, -side, true).concat(arc(a, ra, u, n, -side, side - 2 * Math.PI, true));
  }

  // draw.rs `shading_axis`
  function shadingAxis(a, ra, b, rb) {
    const dx = b[0] - a[0];
    const dy = b[1] - a[1];
    const length = Math.hypot(dx, dy);
    const light = shading.towardsLight;
    let across = length > 1e-3 ? [-dy / length, dx / length] : light;
    if (across[0] * light[0] + across[1] * light[1] < 0) across = [-across[0], -across[1]];
    const middle = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
    const r = length > Math.abs(ra - rb) ? (ra + rb) / 2 : Math.max(ra, rb);
    return [[middle[0] + across[0] * r, middle[1] + across[1] * r],
      [middle[0] - across[0] * r, middle[1] - across[1] * r]];
  }

  // FrameRenderer::plan: shadows, then limbs, heads and dots far to near.
  function plan(v, seconds) {
    const shadows = [];
    const shapes = [];
    const floor = floorAt(seconds);
    figures.forEach(function (figure, index) {
      const first = frameOf(figure, seconds) * figure.points;
      const values = figure.positions.subarray(3 * first, 3 * (first + figure.points));
      const shadow = shadowOf(v, figure, values, floor);
      if (shadow) shadows.push(shadow);
      const scale = function (c) { return v.focal / c[2]; };
      if (figure.dotRadius !== null) {
        for (const p of figure.framed) {
          const c = cameraSpace(v, point(values, p));
          if (c[2] < v.near) continue;
          shapes.push({ depth: c[2], order: shapes.length, kind: "dot", figure: index,
            centre: toPixels(v, c), radius: Math.max(figure.dotRadius * scale(c), 1.2) });
        }
        return;
      }
      let neckDepth = null;
      figure.limbs.forEach(function (limb, limbIndex) {
        const a = cameraSpace(v, point(values, limb[0]));
        const b = cameraSpace(v, point(values, limb[1]));
        if (a[2] < v.near || b[2] < v.near) return;
        const pa = toPixels(v, a);
        const pb = toPixels(v, b);
        const ra = Math.max(limb[2] * scale(a), 0.75);
        const rb = Math.max(limb[3] * scale(b), 0.75);
        const joints = [];
        if (figure.joints.indexOf(limb[0]) >= 0) joints.push([pa, Math.max(ra * shading.jointDot, 0.6)]);
        if (figure.joints.indexOf(limb[1]) >= 0) joints.push([pb, Math.max(rb * shading.jointDot, 0.6)]);
        const depth = (a[2] + b[2]) / 2;
        if (figure.head && figure.head.neck === limbIndex) neckDepth = depth;
        shapes.push({ depth: depth, order: shapes.length, kind: "limb", figure: index,
          outline: capsuleOutline(pa, ra, pb, rb), light: shadingAxis(pa, ra, pb, rb), joints: joints });
      });
      if (figure.head) {
        let centre = point(values, figure.head.base);
        if (figure.head.top !== null) {
          const top = point(values, figure.head.top);
          centre = [(centre[0] + top[0]) / 2, (centre[1] + top[1]) / 2, (centre[2] + top[2]) / 2];
        }
        const c = cameraSpace(v, centre);
        if (c[2] >= v.near) {
          const depth = neckDepth === null ? c[2] : Math.min(c[2], neckDepth - 1e-4 * Math.abs(neckDepth));
          shapes.push({ depth: depth, order: shapes.length, kind: "head", figure: index,
            centre: toPixels(v, c), radius: Math.max(figure.head.radius * scale(c), 1) });
        }
      }
    });
    shapes.sort(function (a, b) { return b.depth - a.depth || a.order - b.order; });
    return { shadows: shadows, shapes: shapes };
  }

  function gradientStops(gradient, at, colours) {
    for (let k = 0; k < 3; k++) gradient.addColorStop(at[k], colours[k]);
    return gradient;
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
    // The grid is laid at height 0 and drawn at the floor of the moment.
    const floor = floorAt(seconds);
    function lifted(p) { return [p[0], p[1] + floor, p[2]]; }
    for (let line = 0; 6 * line < grid.length; line++) {
      const ends = projectSegment(v, lifted(point(grid, 2 * line)), lifted(point(grid, 2 * line + 1)));
      if (ends) { context.moveTo(ends[0][0], ends[0][1]); context.lineTo(ends[1][0], ends[1][1]); }
    }
    context.stroke();
    const frame = plan(v, seconds);
    for (const shadow of frame.shadows) {
      // The unit circle's gradient, stretched onto the ellipse.
      context.save();
      context.translate(shadow.centre[0], shadow.centre[1]);
      context.scale(shadow.radii[0], shadow.radii[1]);
      const gradient = context.createRadialGradient(0, 0, 0, 0, 0, 1);
      [0, 0.5, 1].forEach(function (at, k) {
        gradient.addColorStop(at, "rgba(0,0,0," + shading.shadowAlpha[k] + ")");
      });
      context.fillStyle = gradient;
      context.beginPath();
      context.arc(0, 0, 1, 0, 2 * Math.PI);
      context.fill();
      context.restore();
    }
    context.lineWidth = data.outlineWidth;
    for (const shape of frame.shapes) {
      const shades = figures[shape.figure].shades;
      const colours = [shades.light, shades.base, shades.dark];
      if (shape.kind === "limb") {
        context.beginPath();
        shape.outline.forEach(function (corner, k) {
          if (k === 0) context.moveTo(corner[0], corner[1]); else context.lineTo(corner[0], corner[1]);
        });
        context.closePath();
        const l = shape.light;
        context.fillStyle = gradientStops(context.createLinearGradient(l[0][0], l[0][1], l[1][0], l[1][1]),
          shading.limbStops, colours);
        context.fill();
        context.strokeStyle = shades.outline;
        context.stroke();
        if (shape.joints.length > 0) {
          context.fillStyle = shades.dark;
          context.beginPath();
          for (const joint of shape.joints) {
            context.moveTo(joint[0][0] + joint[1], joint[0][1]);
            context.arc(joint[0][0], joint[0][1], joint[1], 0, 2 * Math.PI);
          }
          context.fill();
        }
      } else if (shape.kind === "head") {
        const c = shape.centre;
        const r = shape.radius;
        const light = shading.towardsLight;
        const highlight = [c[0] + light[0] * shading.headHighlight * r, c[1] + light[1] * shading.headHighlight * r];
        context.fillStyle = gradientStops(
          context.createRadialGradient(highlight[0], highlight[1], 0, c[0], c[1], r), shading.headStops, colours);
        context.beginPath();
        context.arc(c[0], c[1], r, 0, 2 * Math.PI);
        context.fill();
        context.strokeStyle = shades.outline;
        context.stroke();
      } else {
        context.fillStyle = shades.base;
        context.beginPath();
        context.arc(shape.centre[0], shape.centre[1], shape.radius, 0, 2 * Math.PI);
        context.fill();
      }
    }
  }

  // A live page: no clock of its own; each frame the WebSocket sends is drawn as it comes, the
  // camera following the dancer (its points' centre, eased) over the floor under its lowest
  // point. `window.choreoLive` counts what arrived, for whoever drives the page.
  const LIVE_ZOOM_OUT = 1.6;
  function live() {
    playButton.hidden = true;
    slider.hidden = true;
    // The camera was fitted to one pose; a dancer reaches and steps beyond it.
    data.camera = Object.assign({}, data.camera, { distance: data.camera.distance * LIVE_ZOOM_OUT });
    const figure = figures[0];
    const stats = { frames: 0, longestGapMs: 0, ended: false };
    window.choreoLive = stats;
    let last = null;
    let drawn = true;
    const started = performance.now();
    function follow(values) {
      let centre = [0, 0, 0];
      let lowest = Infinity;
      for (let p = 0; p < figure.points; p++) {
        for (let k = 0; k < 3; k++) centre[k] += values[3 * p + k] / figure.points;
        lowest = Math.min(lowest, values[3 * p + 1]);
      }
      const ease = liveTarget ? 0.1 : 1;
      liveTarget = liveTarget
        ? liveTarget.map(function (c, k) { return c + (centre[k] - c) * ease; }) : centre;
      liveFloor = liveFloor === null ? lowest : liveFloor + (lowest - liveFloor) * 0.05;
    }
    function frame() {
      drawn = true;
      draw((performance.now() - started) / 1000);
      counter.textContent = "live \u00b7 frame " + stats.frames;
    }
    const scheme = window.location.protocol === "https:" ? "wss://" : "ws://";
    const socket = new WebSocket(scheme + window.location.host + data.live.socket);
    socket.binaryType = "arraybuffer";
    socket.addEventListener("message", function (event) {
      if (!(event.data instanceof ArrayBuffer)) return;
      const values = new Float32Array(event.data);
      if (values.length !== 3 * figure.points) return;
      const now = performance.now();
      if (last !== null) stats.longestGapMs = Math.max(stats.longestGapMs, now - last);
      last = now;
      stats.frames += 1;
      figure.positions = values;
      figure.frames = 1;
      follow(values);
      if (drawn) { drawn = false; requestAnimationFrame(frame); }
    });
    socket.addEventListener("close", function () {
      stats.ended = true;
      counter.textContent = "live \u00b7 " + stats.frames + " frames \u00b7 the music has ended";
    });
    counter.textContent = "live \u00b7 waiting for the music";
    draw(0);
  }
  if (data.live) { live(); return; }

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
