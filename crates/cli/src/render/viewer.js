// The fcgrasp scene viewer: an orthographic canvas view of the object, the contacts, their
// force arrows or friction cones, the fingers' trajectories and the hand, rotated by
// dragging and zoomed with the wheel. The data comes from the JSON in #scene-data (written
// by crates/cli/src/render/html.rs); every glyph's geometry is computed there, so this file
// only projects and draws. After each full draw it writes a one-line report into
// #render-status (drawn pixels, coloured pixels, errors), which the viewer test reads.
(function () {
  'use strict';

  var BACKGROUND = [255, 255, 255];
  var POINT_FRONT = '#787878';
  var POINT_BACK = '#cdcdcd';
  var POINT_PLAIN = '#969696';
  var HAND = '#3c3c3c';
  // The fraction of the canvas's half-size that the scene's reach fills at zoom 1.
  var FILL = 0.92;
  // Radians per dragged pixel, and the wheel's zoom rate per deltaY unit.
  var DRAG_RATE = 0.01;
  var WHEEL_RATE = 0.0015;
  var MIN_ZOOM = 0.1;
  var MAX_ZOOM = 50;
  // A pixel counts as coloured when its channels differ by more than this (greys do not).
  var COLOURED_SPREAD = 60;

  var status = document.getElementById('render-status');
  var data = JSON.parse(document.getElementById('scene-data').textContent);
  var canvas = document.getElementById('view');
  var selftesting = window.location.hash === '#selftest';
  // The self-test reads the canvas back several times; say so, or the browser warns.
  var ctx = canvas.getContext('2d', { willReadFrequently: selftesting });
  var views = data.views;
  var home = views[views.length - 1];
  var state = { az: home.azimuth, el: home.elevation, zoom: 1 };
  var layers = { points: true, forces: true, trajectories: true, hand: true };
  var pending = false;

  function camera() {
    var sa = Math.sin(state.az), ca = Math.cos(state.az);
    var se = Math.sin(state.el), ce = Math.cos(state.el);
    return {
      right: [ca, sa, 0],
      up: [-se * sa, se * ca, ce],
      toward: [ce * sa, -ce * ca, se]
    };
  }

  function dot(a, b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  }

  function resize() {
    var dpr = window.devicePixelRatio || 1;
    var parent = canvas.parentElement;
    var width = Math.max(200, Math.min(parent ? parent.clientWidth : 900, 1200));
    var height = Math.round(width * 2 / 3);
    canvas.style.width = width + 'px';
    canvas.style.height = height + 'px';
    canvas.width = Math.round(width * dpr);
    canvas.height = Math.round(height * dpr);
  }

  function projector() {
    var cam = camera();
    var w = canvas.width, h = canvas.height;
    var s = state.zoom * FILL * 0.5 * Math.min(w, h) / (data.radius + data.glyphLength);
    var c = data.centre;
    return {
      cam: cam,
      s: s,
      at: function (x, y, z) {
        var d = [x - c[0], y - c[1], z - c[2]];
        return [w / 2 + s * dot(d, cam.right), h / 2 - s * dot(d, cam.up)];
      },
      p: function (q) {
        return this.at(q[0], q[1], q[2]);
      }
    };
  }

  function polyline(pr, path, close) {
    if (path.length === 0) return;
    ctx.beginPath();
    var a = pr.p(path[0]);
    ctx.moveTo(a[0], a[1]);
    for (var i = 1; i < path.length; i++) {
      var b = pr.p(path[i]);
      ctx.lineTo(b[0], b[1]);
    }
    if (close) ctx.closePath();
    ctx.stroke();
  }

  function circle(x, y, r) {
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
  }

  function drawPoints(pr, unit) {
    var pts = data.points, nrm = data.normals, t = pr.cam.toward;
    var n = pts.length / 3, size = 2 * unit;
    // Back-facing points first, lighter; then front-facing, darker.
    var passes = nrm.length === pts.length ? [[POINT_BACK, false], [POINT_FRONT, true]] : [[POINT_PLAIN, null]];
    for (var k = 0; k < passes.length; k++) {
      ctx.fillStyle = passes[k][0];
      ctx.beginPath();
      for (var i = 0; i < n; i++) {
        if (passes[k][1] !== null) {
          var front = nrm[3 * i] * t[0] + nrm[3 * i + 1] * t[1] + nrm[3 * i + 2] * t[2] >= 0;
          if (front !== passes[k][1]) continue;
        }
        var q = pr.at(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
        ctx.rect(q[0] - size / 2, q[1] - size / 2, size, size);
      }
      ctx.fill();
    }
  }

  function drawForces(pr, unit) {
    data.contacts.forEach(function (c) {
      var apex = pr.p(c.position);
      ctx.strokeStyle = c.colour;
      if (c.tail) {
        var tail = pr.p(c.tail);
        ctx.lineWidth = 2 * unit;
        ctx.beginPath();
        ctx.moveTo(tail[0], tail[1]);
        ctx.lineTo(apex[0], apex[1]);
        ctx.stroke();
        var dx = apex[0] - tail[0], dy = apex[1] - tail[1];
        var len = Math.sqrt(dx * dx + dy * dy);
        if (len >= unit) {
          var ux = dx / len, uy = dy / len, head = Math.min(0.3 * len, 12 * unit), wing = head / 2;
          var bx = apex[0] - head * ux, by = apex[1] - head * uy;
          ctx.beginPath();
          ctx.moveTo(bx - wing * uy, by + wing * ux);
          ctx.lineTo(apex[0], apex[1]);
          ctx.lineTo(bx + wing * uy, by - wing * ux);
          ctx.stroke();
        }
      }
      if (c.rim.length > 0) {
        ctx.lineWidth = unit;
        ctx.beginPath();
        c.rim.forEach(function (q) {
          var r = pr.p(q);
          ctx.moveTo(apex[0], apex[1]);
          ctx.lineTo(r[0], r[1]);
        });
        ctx.stroke();
        polyline(pr, c.rim, true);
      }
    });
  }

  function drawContacts(pr, unit) {
    var t = pr.cam.toward;
    data.contacts.forEach(function (c) {
      var q = pr.p(c.position);
      circle(q[0], q[1], 6 * unit);
      if (dot(c.normal, t) >= 0) {
        ctx.fillStyle = c.colour;
        ctx.fill();
        ctx.strokeStyle = '#000000';
        ctx.lineWidth = unit;
      } else {
        ctx.fillStyle = '#ffffff';
        ctx.fill();
        ctx.strokeStyle = c.colour;
        ctx.lineWidth = 2 * unit;
      }
      ctx.stroke();
    });
  }

  function draw() {
    var unit = window.devicePixelRatio || 1;
    var pr = projector();
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = 'rgb(' + BACKGROUND.join(',') + ')';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.lineJoin = 'round';
    ctx.lineCap = 'round';
    if (layers.points) drawPoints(pr, unit);
    if (layers.trajectories) {
      data.trajectories.forEach(function (tr) {
        ctx.strokeStyle = tr.colour;
        ctx.lineWidth = 2 * unit;
        polyline(pr, tr.path, false);
        if (tr.path.length > 0) {
          var s = pr.p(tr.path[0]);
          ctx.lineWidth = unit;
          circle(s[0], s[1], 3 * unit);
          ctx.stroke();
        }
      });
    }
    if (layers.hand) {
      data.fingers.forEach(function (f, i) {
        // Capsules of the link radius: a round-capped stroke as wide as the capsule.
        var r = (data.fingerRadius && data.fingerRadius[i]) ? data.fingerRadius[i] * pr.s : 0;
        ctx.save();
        if (r > 1.5 * unit) ctx.globalAlpha = 0.45;
        ctx.strokeStyle = HAND;
        ctx.fillStyle = HAND;
        ctx.lineWidth = Math.max(3 * unit, 2 * r);
        ctx.lineCap = 'round';
        ctx.lineJoin = 'round';
        polyline(pr, f, false);
        f.forEach(function (j) {
          var q = pr.p(j);
          circle(q[0], q[1], Math.max(3 * unit, r));
          ctx.fill();
        });
        ctx.restore();
      });
    }
    if (layers.forces) drawForces(pr, unit);
    drawContacts(pr, unit);
  }

  function redraw() {
    if (pending) return;
    pending = true;
    window.requestAnimationFrame(function () {
      pending = false;
      draw();
    });
  }

  // Pixel statistics of the canvas: how many differ from the background, how many are
  // coloured, and a hash of the image.
  function stats() {
    var px = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
    var drawn = 0, coloured = 0, hash = 2166136261;
    for (var i = 0; i < px.length; i += 4) {
      var r = px[i], g = px[i + 1], b = px[i + 2];
      if (r !== BACKGROUND[0] || g !== BACKGROUND[1] || b !== BACKGROUND[2]) {
        drawn++;
        hash = Math.imul(hash ^ (i + r * 65536 + g * 256 + b), 16777619) >>> 0;
      }
      if (Math.max(r, g, b) - Math.min(r, g, b) > COLOURED_SPREAD) coloured++;
    }
    return { drawn: drawn, coloured: coloured, hash: hash };
  }

  function report(s, interaction) {
    var errors = window.fcgraspErrors || [];
    var line = 'status=' + (errors.length === 0 ? 'ok' : 'error') + ' pixels=' + s.drawn +
      ' coloured=' + s.coloured + ' errors=' + errors.length + ' interaction=' + interaction;
    status.textContent = [line].concat(errors).join('\n');
  }

  function setView(v) {
    state.az = v.azimuth;
    state.el = v.elevation;
    state.zoom = 1;
    redraw();
  }

  function controls() {
    // Without a hand there is nothing to toggle.
    var handBox = document.getElementById('layer-hand');
    if (handBox && data.fingers.length === 0) handBox.parentElement.hidden = true;
    Object.keys(layers).forEach(function (name) {
      var box = document.getElementById('layer-' + name);
      if (!box) return;
      box.checked = layers[name];
      box.addEventListener('change', function () {
        layers[name] = box.checked;
        redraw();
      });
    });
    var bar = document.getElementById('views');
    views.forEach(function (v) {
      var b = document.createElement('button');
      b.type = 'button';
      b.textContent = v.name;
      b.addEventListener('click', function () { setView(v); });
      bar.appendChild(b);
    });
    var legend = document.getElementById('legend');
    var fingers = {};
    data.contacts.forEach(function (c, f) { fingers[f] = c.colour; });
    data.trajectories.forEach(function (t) { fingers[t.finger] = t.colour; });
    Object.keys(fingers).sort(function (a, b) { return a - b; }).forEach(function (f) {
      var item = document.createElement('span');
      var swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = fingers[f];
      item.appendChild(swatch);
      item.appendChild(document.createTextNode('finger ' + f));
      legend.appendChild(item);
    });
  }

  var drag = null;
  canvas.addEventListener('mousedown', function (e) {
    drag = { x: e.clientX, y: e.clientY };
    e.preventDefault();
  });
  window.addEventListener('mousemove', function (e) {
    if (!drag) return;
    state.az -= (e.clientX - drag.x) * DRAG_RATE;
    state.el = Math.max(-Math.PI / 2, Math.min(Math.PI / 2, state.el + (e.clientY - drag.y) * DRAG_RATE));
    drag = { x: e.clientX, y: e.clientY };
    redraw();
  });
  window.addEventListener('mouseup', function () { drag = null; });
  canvas.addEventListener('wheel', function (e) {
    e.preventDefault();
    state.zoom = Math.max(MIN_ZOOM, Math.min(MAX_ZOOM, state.zoom * Math.exp(-e.deltaY * WHEEL_RATE)));
    redraw();
  }, { passive: false });
  canvas.addEventListener('dblclick', function () { setView(home); });
  window.addEventListener('resize', function () {
    resize();
    redraw();
  });

  // `#selftest`: drag and wheel through the real handlers, then check the view moved.
  function selftest() {
    var before = stats();
    var from = { az: state.az, el: state.el, zoom: state.zoom };
    var r = canvas.getBoundingClientRect();
    var x = r.left + r.width / 2, y = r.top + r.height / 2;
    canvas.dispatchEvent(new MouseEvent('mousedown', { clientX: x, clientY: y, bubbles: true, cancelable: true }));
    window.dispatchEvent(new MouseEvent('mousemove', { clientX: x + 60, clientY: y + 30, bubbles: true }));
    window.dispatchEvent(new MouseEvent('mouseup', { clientX: x + 60, clientY: y + 30, bubbles: true }));
    canvas.dispatchEvent(new WheelEvent('wheel', { deltaY: -200, bubbles: true, cancelable: true }));
    draw();
    var after = stats();
    var moved = state.az !== from.az && state.el !== from.el && state.zoom > from.zoom;
    return moved && after.hash !== before.hash ? 'changed' : 'unchanged';
  }

  try {
    resize();
    controls();
    draw();
    var interaction = selftesting ? selftest() : 'skipped';
    if (interaction !== 'skipped') setView(home);
    draw();
    report(stats(), interaction);
  } catch (e) {
    (window.fcgraspErrors = window.fcgraspErrors || []).push(String(e && e.stack || e));
    status.textContent = 'status=error errors=' + window.fcgraspErrors.length + '\n' + window.fcgraspErrors.join('\n');
    throw e;
  }
})();
