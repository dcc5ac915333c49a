// mott-viz viewer: a small Canvas 2D renderer of the solve report embedded
// in this page (script#mott-data). Orthographic camera orbiting the scene,
// flat-shaded polygons sorted far to near (painter's algorithm), back faces
// culled. No network, no library.
(function () {
  'use strict';

  var statusEl = document.getElementById('status');
  function setStatus(state, msg) {
    document.body.setAttribute('data-status', state);
    statusEl.textContent = msg;
    statusEl.className = state;
  }
  window.addEventListener('error', function (e) {
    setStatus('error', 'script error: ' + (e && e.message ? e.message : String(e)));
  });

  // ---------- small vector helpers ----------
  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function scale(a, s) { return [a[0] * s, a[1] * s, a[2] * s]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function norm(a) { return Math.sqrt(dot(a, a)); }
  function unit(a) { var n = norm(a); return n > 0 ? scale(a, 1 / n) : [0, 0, 0]; }
  function apply(pose, p) {
    var r = pose.rotation, t = pose.translation;
    return [
      r[0][0] * p[0] + r[0][1] * p[1] + r[0][2] * p[2] + t[0],
      r[1][0] * p[0] + r[1][1] * p[1] + r[1][2] * p[2] + t[1],
      r[2][0] * p[0] + r[2][1] * p[1] + r[2][2] * p[2] + t[2]
    ];
  }
  function newell(pts) {
    var n = [0, 0, 0];
    for (var i = 0; i < pts.length; i++) {
      var a = pts[i], b = pts[(i + 1) % pts.length];
      n[0] += (a[1] - b[1]) * (a[2] + b[2]);
      n[1] += (a[2] - b[2]) * (a[0] + b[0]);
      n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    return n;
  }
  function centroid(pts) {
    var c = [0, 0, 0];
    for (var i = 0; i < pts.length; i++) { c = add(c, pts[i]); }
    return scale(c, 1 / Math.max(1, pts.length));
  }
  function num(x) { return typeof x === 'number' && isFinite(x); }

  // ---------- formatting ----------
  function fmtLen(m) {
    if (!num(m)) { return 'n/a'; }
    var a = Math.abs(m);
    if (a < 0.01) { return (m * 1000).toFixed(2) + ' mm'; }
    if (a < 1) { return (m * 100).toFixed(2) + ' cm'; }
    return m.toFixed(3) + ' m';
  }
  function clearClass(c) {
    if (!num(c)) { return 'na'; }
    if (c < 0) { return 'bad'; }
    if (c < 0.01) { return 'near'; }
    return 'ok';
  }
  var CLASS_COLOR = { bad: '#c62828', near: '#c77c02', ok: '#2e7d32', na: '#777' };
  function niceStep(range, target) {
    var raw = Math.max(range / target, 1e-12);
    var mag = Math.pow(10, Math.floor(Math.log10(raw)));
    var r = raw / mag;
    return (r <= 1 ? 1 : r <= 2 ? 2 : r <= 5 ? 5 : 10) * mag;
  }
  function ticks(lo, hi, step) {
    var out = [], first = Math.ceil(lo / step - 1e-9), last = Math.floor(hi / step + 1e-9);
    if (last - first > 200) { return out; }
    for (var i = first; i <= last; i++) { out.push(i * step); }
    return out;
  }
  function fmtTick(v, step) {
    var d = Math.max(0, -Math.floor(Math.log10(step)));
    var s = v.toFixed(d);
    return /^-0(\.0*)?$/.test(s) ? s.slice(1) : s;
  }

  var COLORS = {
    moving: [214, 58, 47], statik: [76, 165, 90], smooth: [66, 133, 204],
    highlight: [242, 176, 30], bg: '#ffffff'
  };
  function rgb(c, k) {
    return 'rgb(' + Math.round(Math.min(255, c[0] * k)) + ',' + Math.round(Math.min(255, c[1] * k)) + ',' +
      Math.round(Math.min(255, c[2] * k)) + ')';
  }

  function main() {
    var data = JSON.parse(document.getElementById('mott-data').textContent);
    var rep = data.report;
    var K = Math.max(1, data.knots | 0);
    var bounds = data.bounds;
    var bodies = rep.bodies.map(function (b, i) {
      return {
        name: b.name,
        moving: b.kind !== 'static',
        verts: b.vertices,
        faces: b.faces,
        poses: b.poses,
        smooth: data.smoothed && data.smoothed[i] ? data.smoothed[i] : null,
        inset: b.inset
      };
    });
    var pairs = rep.pairs;
    var minClear = data.min_clearance;
    var hasSmooth = bodies.some(function (b) { return !!b.smooth; });

    var st = {
      knot: 0, az: data.camera.azimuth, el: data.camera.elevation, zoom: 1, pan: [0, 0],
      exact: true, smooth: !!data.show_smoothed && hasSmooth,
      path: !rep.bodies.some(function (b) { return b.kind === 'robot_link'; }), names: false,
      playing: false, timer: null, speed: 1, selected: -1
    };

    // ---------- page text ----------
    document.title = rep.scene + ' — mott viewer';
    document.getElementById('title').textContent = rep.scene + ' — ' + rep.method + ', rho ' + rep.rho +
      ', ' + rep.smoothing + ' smoothing';
    var sub1 = document.getElementById('subtitle');
    sub1.textContent = (rep.success ? 'success' : 'FAILED') + ' · ' + rep.status +
      ' · min exact clearance ' + fmtLen(rep.min_exact_clearance) + ' (at knots ' + fmtLen(rep.min_knot_clearance) +
      ') · ' + K + ' knots · ' + rep.iterations + ' iterations in ' + rep.rounds + ' round' + (rep.rounds === 1 ? '' : 's') +
      (rep.failure ? ' · ' + (rep.failure.length > 140 ? rep.failure.slice(0, 140) + '…' : rep.failure) : '');
    sub1.title = rep.failure || '';
    sub1.style.color = CLASS_COLOR[clearClass(rep.min_exact_clearance)];
    var facts = [
      ['scene', rep.scene], ['method', rep.method], ['rho', rep.rho], ['smoothing', rep.smoothing],
      ['safe mode', rep.safe ? 'on' : 'off'], ['success', rep.success ? 'yes' : 'no'], ['status', rep.status],
      ['failure', rep.failure || 'none'],
      ['solve time', num(rep.solve_ms) ? rep.solve_ms.toFixed(1) + ' ms' : 'n/a'],
      ['iterations', rep.iterations], ['rounds', rep.rounds],
      ['cost', num(rep.cost) ? rep.cost.toPrecision(6) : 'n/a'],
      ['min exact clearance', fmtLen(rep.min_exact_clearance)],
      ['min knot clearance', fmtLen(rep.min_knot_clearance)],
      ['bodies', bodies.length], ['pairs', pairs.length]
    ];
    if (data.smoothed_error) { facts.push(['smoothed sets', data.smoothed_error]); }
    var ftb = document.querySelector('#facts tbody');
    facts.forEach(function (f) {
      var tr = document.createElement('tr');
      var a = document.createElement('td'); a.textContent = f[0];
      var b = document.createElement('td'); b.textContent = String(f[1]);
      tr.appendChild(a); tr.appendChild(b); ftb.appendChild(tr);
    });
    var legendMoving = (data.legend && data.legend.length ? data.legend : [{ label: 'moving', color: COLORS.moving }])
      .map(function (e) {
        var div = document.createElement('div');
        var sw = document.createElement('span');
        sw.className = 'sw'; sw.style.background = rgb(e.color, 1);
        div.appendChild(sw); div.appendChild(document.createTextNode(e.label + (data.legend && data.legend.length > 1 ? '' : ' (moving)')));
        return div;
      });
    document.getElementById('legend').innerHTML =
      '<div><span class="sw" style="background:' + rgb(COLORS.statik, 1) + '"></span>static body</div>' +
      '<div><span class="sw" style="background:' + rgb(COLORS.smooth, 1) + '"></span>smoothed set (rho ' + rep.rho + ')</div>' +
      '<div><span class="sw" style="background:' + rgb(COLORS.highlight, 1) + '"></span>selected pair</div>';
    var legendEl = document.getElementById('legend');
    legendMoving.forEach(function (d, k) { legendEl.insertBefore(d, legendEl.children[1 + k]); });

    // ---------- pair table ----------
    var tbody = document.querySelector('#pairs tbody');
    var rows = pairs.map(function (p, i) {
      var tr = document.createElement('tr');
      tr.className = 'pair';
      var cells = [0, 1, 2, 3].map(function () { var td = document.createElement('td'); tr.appendChild(td); return td; });
      cells[0].textContent = p.name + (p.certified ? ' ✓' : '');
      cells[0].title = p.certified ? 'every segment certified collision-free' : 'segments sampled, not certified';
      var segMin = (p.segment_min || []).reduce(function (m, x) { return num(x) ? Math.min(m, x) : m; }, Infinity);
      cells[3].textContent = fmtLen(segMin === Infinity ? NaN : segMin);
      cells[3].className = clearClass(segMin === Infinity ? NaN : segMin);
      tr.addEventListener('click', function () {
        st.selected = st.selected === i ? -1 : i;
        update();
      });
      tbody.appendChild(tr);
      return cells;
    });

    // ---------- controls ----------
    var slider = document.getElementById('slider');
    slider.max = String(K - 1);
    var playBtn = document.getElementById('play');
    var smoothBox = document.getElementById('show-smooth');
    smoothBox.checked = st.smooth;
    document.getElementById('show-path').checked = st.path;
    smoothBox.disabled = !hasSmooth;
    function setKnot(k) {
      st.knot = Math.max(0, Math.min(K - 1, k | 0));
      slider.value = String(st.knot);
      update();
    }
    slider.addEventListener('input', function () { setKnot(parseInt(slider.value, 10)); });
    function setPlaying(on) {
      st.playing = on;
      if (st.timer) { clearInterval(st.timer); st.timer = null; }
      playBtn.innerHTML = on ? '&#10074;&#10074; pause' : '&#9654; play';
      if (on) {
        if (st.knot >= K - 1) { setKnot(0); }
        st.timer = setInterval(function () {
          if (st.knot >= K - 1) { setPlaying(false); return; }
          setKnot(st.knot + 1);
        }, 1000 / (8 * st.speed));
      }
    }
    playBtn.addEventListener('click', function () { setPlaying(!st.playing); });
    document.getElementById('speed').addEventListener('change', function (e) {
      st.speed = parseFloat(e.target.value) || 1;
      if (st.playing) { setPlaying(true); }
    });
    document.getElementById('show-exact').addEventListener('change', function (e) { st.exact = e.target.checked; update(); });
    smoothBox.addEventListener('change', function (e) { st.smooth = e.target.checked; update(); });
    document.getElementById('show-path').addEventListener('change', function (e) { st.path = e.target.checked; update(); });
    document.getElementById('show-names').addEventListener('change', function (e) { st.names = e.target.checked; update(); });
    function resetView() {
      st.az = data.camera.azimuth; st.el = data.camera.elevation; st.zoom = 1; st.pan = [0, 0]; update();
    }
    document.getElementById('reset').addEventListener('click', resetView);
    document.addEventListener('keydown', function (e) {
      if (e.target && (e.target.tagName === 'INPUT' && e.target.type !== 'range' || e.target.tagName === 'SELECT')) { return; }
      if (e.key === ' ') { e.preventDefault(); setPlaying(!st.playing); }
      else if (e.key === 'ArrowRight') { e.preventDefault(); setKnot(st.knot + 1); }
      else if (e.key === 'ArrowLeft') { e.preventDefault(); setKnot(st.knot - 1); }
      else if (e.key === 'Home') { setKnot(0); }
      else if (e.key === 'End') { setKnot(K - 1); }
    });

    // ---------- mouse: orbit, pan, zoom ----------
    var canvas = document.getElementById('view');
    var drag = null;
    canvas.addEventListener('contextmenu', function (e) { e.preventDefault(); });
    canvas.addEventListener('pointerdown', function (e) {
      drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 || e.button === 1 };
      canvas.classList.add('dragging');
      try { if (canvas.setPointerCapture) { canvas.setPointerCapture(e.pointerId); } } catch (err) { /* synthetic or stale pointer */ }
    });
    canvas.addEventListener('pointermove', function (e) {
      if (!drag) { return; }
      var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) {
        st.pan = [st.pan[0] + dx, st.pan[1] + dy];
      } else {
        st.az -= dx * 0.008;
        st.el = Math.max(-1.55, Math.min(1.55, st.el + dy * 0.008));
      }
      render();
    });
    function endDrag() { drag = null; canvas.classList.remove('dragging'); }
    canvas.addEventListener('pointerup', endDrag);
    canvas.addEventListener('pointercancel', endDrag);
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      var f = Math.exp(-e.deltaY * 0.0015);
      st.zoom = Math.max(0.05, Math.min(50, st.zoom * f));
      st.pan = [st.pan[0] * f, st.pan[1] * f];
      render();
    }, { passive: false });
    canvas.addEventListener('dblclick', resetView);
    window.addEventListener('resize', function () { update(); });

    // ---------- the camera ----------
    function camera() {
      var se = Math.sin(st.el), ce = Math.cos(st.el), sa = Math.sin(st.az), ca = Math.cos(st.az);
      return {
        toward: [ce * ca, ce * sa, se],
        right: [-sa, ca, 0],
        up: [-se * ca, -se * sa, ce]
      };
    }
    function corners(b) {
      var out = [];
      for (var i = 0; i < 8; i++) {
        out.push([i & 1 ? b.hi[0] : b.lo[0], i & 2 ? b.hi[1] : b.lo[1], i & 4 ? b.hi[2] : b.lo[2]]);
      }
      return out;
    }
    function projector(cam, w, h) {
      // fit the scene's bounding sphere, so that orbiting keeps the scale
      var c = scale(add(bounds.lo, bounds.hi), 0.5);
      var r = Math.max(1e-6, 0.5 * norm(sub(bounds.hi, bounds.lo)));
      var s = st.zoom * 0.5 * Math.min(w, h) / (r * 1.08);
      var cx = w / 2 + st.pan[0], cy = h / 2 + st.pan[1];
      return {
        cam: cam,
        s: s,
        p: function (q) {
          var d = sub(q, c);
          return [cx + s * dot(d, cam.right), cy - s * dot(d, cam.up), dot(d, cam.toward)];
        }
      };
    }

    // ---------- drawing ----------
    var ctx = canvas.getContext('2d');
    if (!ctx) { throw new Error('no 2D canvas context'); }
    function sizeCanvas(cv) {
      var dpr = window.devicePixelRatio || 1;
      var w = Math.max(1, cv.clientWidth), h = Math.max(1, cv.clientHeight);
      if (cv.width !== Math.round(w * dpr) || cv.height !== Math.round(h * dpr)) {
        cv.width = Math.round(w * dpr); cv.height = Math.round(h * dpr);
      }
      var c2 = cv.getContext('2d');
      c2.setTransform(dpr, 0, 0, dpr, 0, 0);
      return { w: w, h: h, ctx: c2 };
    }
    function worldVerts(b, verts, k) {
      var pose = b.poses[Math.min(k, b.poses.length - 1)];
      return verts.map(function (v) { return apply(pose, v); });
    }
    function shadeOf(cam, n) {
      var light = unit(add(add(scale(cam.toward, 0.6), scale(cam.up, 0.7)), scale(cam.right, -0.4)));
      return 0.45 + 0.6 * Math.max(0, dot(n, light));
    }
    function outwardNormal(pts, center) {
      var n = newell(pts), len = norm(n);
      if (!(len > 0)) { return null; }
      n = scale(n, 1 / len);
      return dot(n, sub(centroid(pts), center)) < 0 ? scale(n, -1) : n;
    }
    function pushPolys(P, pts, n, color, mode, out) {
      if (dot(n, P.cam.toward) <= 1e-9) { return; }
      var q = pts.map(P.p);
      var depth = 0;
      for (var i = 0; i < q.length; i++) { depth += q[i][2]; }
      out.push({ q: q, depth: depth / q.length, fill: mode === 'wire' ? null : rgb(color, shadeOf(P.cam, n)),
        stroke: mode === 'solid' ? rgb(color, 0.5) : mode === 'wire' ? 'rgba(40,40,40,0.85)' : null });
    }
    // a face plane of one convex body with the other wholly outside decides
    // which is painted first; null when none does
    function before(a, b, toward) {
      var pairsAB = [[a, b, false], [b, a, true]];
      for (var s = 0; s < 2; s++) {
        var first = pairsAB[s][0], second = pairsAB[s][1], flip = pairsAB[s][2];
        for (var i = 0; i < first.planes.length; i++) {
          var n = first.planes[i][0], off = first.planes[i][1];
          var facing = dot(n, toward);
          if (Math.abs(facing) < 1e-9) { continue; }
          var outside = true;
          for (var j = 0; j < second.verts.length && outside; j++) {
            if (dot(n, second.verts[j]) < off - 1e-9) { outside = false; }
          }
          if (outside) { return (facing > 0) !== flip; }
        }
      }
      return null;
    }
    function paintingOrder(items, toward) {
      var n = items.length, after = [], indeg = [], i, j;
      for (i = 0; i < n; i++) { after.push([]); indeg.push(0); }
      for (i = 0; i < n; i++) {
        for (j = i + 1; j < n; j++) {
          var a = items[i], b = items[j];
          if (a.rect[0] > b.rect[2] || b.rect[0] > a.rect[2] || a.rect[1] > b.rect[3] || b.rect[1] > a.rect[3]) { continue; }
          var f = before(a, b, toward);
          if (f === null) { f = a.depth <= b.depth; }
          if (f) { after[i].push(j); indeg[j]++; } else { after[j].push(i); indeg[i]++; }
        }
      }
      var done = [], order = [];
      for (i = 0; i < n; i++) { done.push(false); }
      while (order.length < n) {
        var pick = -1, pickFree = false;
        for (i = 0; i < n; i++) {
          if (done[i]) { continue; }
          var free = indeg[i] === 0;
          if (pick < 0 || (free && !pickFree) || (free === pickFree && items[i].depth < items[pick].depth)) { pick = i; pickFree = free; }
        }
        done[pick] = true; order.push(pick);
        for (j = 0; j < after[pick].length; j++) { indeg[after[pick][j]]--; }
      }
      return order;
    }
    function zCorner(P) {
      var lo = bounds.lo, hi = bounds.hi;
      var cs = [[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]];
      function key(c) { var q = P.p([c[0], c[1], lo[2]]); return Math.round(q[0] / 3) * 1e6 + q[2]; }
      var best = cs[0];
      cs.forEach(function (c) { if (key(c) < key(best)) { best = c; } });
      return best;
    }
    function steps() {
      var size = sub(bounds.hi, bounds.lo);
      return { xy: niceStep(Math.max(size[0], size[1]), 5), z: niceStep(size[2], 5) };
    }
    function drawFloor(g, P) {
      var lo = bounds.lo, hi = bounds.hi, z0 = lo[2], st2 = steps();
      var f = [[lo[0], lo[1], z0], [hi[0], lo[1], z0], [hi[0], hi[1], z0], [lo[0], hi[1], z0]].map(P.p);
      g.fillStyle = '#f3f3f3';
      g.beginPath(); g.moveTo(f[0][0], f[0][1]);
      for (var i = 1; i < 4; i++) { g.lineTo(f[i][0], f[i][1]); }
      g.closePath(); g.fill();
      g.strokeStyle = '#d4d4d4'; g.lineWidth = 1;
      function seg(a, b) { var p = P.p(a), q = P.p(b); g.beginPath(); g.moveTo(p[0], p[1]); g.lineTo(q[0], q[1]); g.stroke(); }
      ticks(lo[0], hi[0], st2.xy).forEach(function (x) { seg([x, lo[1], z0], [x, hi[1], z0]); });
      ticks(lo[1], hi[1], st2.xy).forEach(function (y) { seg([lo[0], y, z0], [hi[0], y, z0]); });
      g.strokeStyle = '#888';
      for (i = 0; i < 4; i++) { g.beginPath(); g.moveTo(f[i][0], f[i][1]); g.lineTo(f[(i + 1) % 4][0], f[(i + 1) % 4][1]); g.stroke(); }
      var c = zCorner(P);
      seg([c[0], c[1], z0], [c[0], c[1], hi[2]]);
      ticks(lo[2], hi[2], st2.z).forEach(function (z) {
        var p = P.p([c[0], c[1], z]);
        g.beginPath(); g.moveTo(p[0], p[1]); g.lineTo(p[0] - 5, p[1]); g.stroke();
      });
    }
    function drawLabels(g, P) {
      var lo = bounds.lo, hi = bounds.hi, z0 = lo[2], st2 = steps();
      var t = P.cam.toward;
      var yf = t[1] > 0 ? hi[1] : lo[1], xf = t[0] > 0 ? hi[0] : lo[0];
      var mid = P.p([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, z0]);
      g.fillStyle = '#333';
      function edge(p, q, values, step, name, shift) {
        var ex = q[0] - p[0], ey = q[1] - p[1], len = Math.max(1e-9, Math.sqrt(ex * ex + ey * ey));
        var n = [-ey / len, ex / len];
        var m = [(p[0] + q[0]) / 2, (p[1] + q[1]) / 2];
        if (n[0] * (m[0] - mid[0]) + n[1] * (m[1] - mid[1]) < 0) { n = [-n[0], -n[1]]; }
        g.textAlign = n[0] < -0.4 ? 'right' : n[0] > 0.4 ? 'left' : 'center';
        g.textBaseline = n[1] < -0.4 ? 'bottom' : n[1] > 0.4 ? 'top' : 'middle';
        g.font = '12px sans-serif';
        values.forEach(function (v) { g.fillText(fmtTick(v[0], step), v[1][0] + 9 * n[0], v[1][1] + 9 * n[1]); });
        var f = 0.5 + Math.max(0, Math.min(0.5, shift));
        g.font = '13px sans-serif';
        g.fillText(name, p[0] + f * ex + 28 * n[0], p[1] + f * ey + 28 * n[1]);
      }
      edge(P.p([lo[0], yf, z0]), P.p([hi[0], yf, z0]),
        ticks(lo[0], hi[0], st2.xy).map(function (x) { return [x, P.p([x, yf, z0])]; }), st2.xy, 'x (m)',
        0.5 * st2.xy / Math.max(1e-9, hi[0] - lo[0]));
      edge(P.p([xf, lo[1], z0]), P.p([xf, hi[1], z0]),
        ticks(lo[1], hi[1], st2.xy).map(function (y) { return [y, P.p([xf, y, z0])]; }), st2.xy, 'y (m)',
        0.5 * st2.xy / Math.max(1e-9, hi[1] - lo[1]));
      var c = zCorner(P);
      g.textAlign = 'right'; g.textBaseline = 'middle'; g.font = '12px sans-serif';
      ticks(lo[2], hi[2], st2.z).forEach(function (z) {
        var p = P.p([c[0], c[1], z]);
        g.fillText(fmtTick(z, st2.z), p[0] - 8, p[1]);
      });
      var top = P.p([c[0], c[1], hi[2]]);
      g.textAlign = 'center'; g.textBaseline = 'bottom'; g.font = '13px sans-serif';
      g.fillText('z (m)', top[0], top[1] - 8);
    }
    function drawTriad(g, cam, h) {
      var o = [44, h - 44], L = 26;
      [[[1, 0, 0], '#d62728', 'x'], [[0, 1, 0], '#2ca02c', 'y'], [[0, 0, 1], '#1f77b4', 'z']].forEach(function (a) {
        var dx = dot(a[0], cam.right) * L, dy = -dot(a[0], cam.up) * L;
        g.strokeStyle = a[1]; g.lineWidth = 2.5;
        g.beginPath(); g.moveTo(o[0], o[1]); g.lineTo(o[0] + dx, o[1] + dy); g.stroke();
        g.fillStyle = a[1]; g.font = 'bold 12px sans-serif'; g.textAlign = 'center'; g.textBaseline = 'middle';
        g.fillText(a[2], o[0] + dx * 1.35, o[1] + dy * 1.35);
      });
      g.lineWidth = 1;
    }
    function render() {
      var v = sizeCanvas(canvas), g = v.ctx;
      g.fillStyle = COLORS.bg; g.fillRect(0, 0, v.w, v.h);
      var cam = camera(), P = projector(cam, v.w, v.h);
      drawFloor(g, P);
      var sel = st.selected >= 0 ? pairs[st.selected] : null;
      var items = [];
      bodies.forEach(function (b, i) {
        var picked = sel && (sel.body_a === i || sel.body_b === i);
        var own = data.colors && data.colors[i] ? data.colors[i] : b.moving ? COLORS.moving : COLORS.statik;
        var base = picked ? COLORS.highlight : own;
        var wv = worldVerts(b, b.verts, st.knot);
        var center = centroid(wv);
        var item = { polys: [], planes: [], verts: wv, depth: P.p(center)[2], rect: [Infinity, Infinity, -Infinity, -Infinity] };
        wv.forEach(function (v) {
          var q = P.p(v);
          item.rect = [Math.min(item.rect[0], q[0]), Math.min(item.rect[1], q[1]), Math.max(item.rect[2], q[0]), Math.max(item.rect[3], q[1])];
        });
        var showSmooth = st.smooth && b.smooth;
        b.faces.forEach(function (f) {
          var pts = f.map(function (j) { return wv[j]; });
          var n = outwardNormal(pts, center);
          if (!n) { return; }
          item.planes.push([n, dot(n, pts[0])]);
          if (st.exact) { pushPolys(P, pts, n, base, showSmooth ? 'wire' : 'solid', item.polys); }
        });
        if (showSmooth) {
          var sv = worldVerts(b, b.smooth.vertices, st.knot);
          var sc = centroid(sv);
          var col = picked ? COLORS.highlight : [0, 1, 2].map(function (c) { return Math.round(base[c] * 0.55 + COLORS.smooth[c] * 0.45); });
          b.smooth.triangles.forEach(function (t) {
            var pts = [sv[t[0]], sv[t[1]], sv[t[2]]];
            var n = outwardNormal(pts, sc);
            if (n) { pushPolys(P, pts, n, col, 'smooth', item.polys); }
          });
        }
        item.polys.sort(function (x, y) {
          var ox = x.fill ? 0 : 1, oy = y.fill ? 0 : 1;
          return ox !== oy ? ox - oy : x.depth - y.depth;
        });
        items.push(item);
      });
      var drawnPolys = 0;
      g.lineJoin = 'round';
      paintingOrder(items, cam.toward).forEach(function (idx) {
        var ps = items[idx].polys;
        for (var i = 0; i < ps.length; i++) {
          var p = ps[i];
          g.beginPath(); g.moveTo(p.q[0][0], p.q[0][1]);
          for (var j = 1; j < p.q.length; j++) { g.lineTo(p.q[j][0], p.q[j][1]); }
          g.closePath();
          if (p.fill) {
            g.fillStyle = p.fill; g.fill();
            if (!p.stroke) { g.strokeStyle = p.fill; g.lineWidth = 0.6; g.stroke(); }
          }
          if (p.stroke) { g.strokeStyle = p.stroke; g.lineWidth = 1; g.stroke(); }
          drawnPolys++;
        }
      });
      if (st.path) {
        bodies.forEach(function (b) {
          if (!b.moving || b.poses.length < 2) { return; }
          var c = centroid(b.verts);
          var pts = b.poses.map(function (pose) { return P.p(apply(pose, c)); });
          g.strokeStyle = 'rgba(64,16,16,0.7)'; g.lineWidth = 1.2;
          g.beginPath(); g.moveTo(pts[0][0], pts[0][1]);
          for (var k = 1; k < pts.length; k++) { g.lineTo(pts[k][0], pts[k][1]); }
          g.stroke();
          g.fillStyle = 'rgba(64,16,16,0.8)';
          pts.forEach(function (q, k) {
            g.beginPath(); g.arc(q[0], q[1], k === st.knot ? 4 : 1.8, 0, 2 * Math.PI); g.fill();
          });
        });
      }
      if (st.names) {
        g.font = '12px sans-serif'; g.textAlign = 'center'; g.textBaseline = 'middle';
        bodies.forEach(function (b) {
          var q = P.p(centroid(worldVerts(b, b.verts, st.knot)));
          g.lineWidth = 3; g.strokeStyle = 'rgba(255,255,255,0.85)'; g.strokeText(b.name, q[0], q[1]);
          g.fillStyle = '#111'; g.fillText(b.name, q[0], q[1]);
        });
        g.lineWidth = 1;
      }
      drawLabels(g, P);
      drawTriad(g, cam, v.h);
      return drawnPolys;
    }
    function renderPlot() {
      var cv = document.getElementById('plot');
      var v = sizeCanvas(cv), g = v.ctx, w = v.w, h = v.h;
      g.fillStyle = '#fff'; g.fillRect(0, 0, w, h);
      var left = 64, right = 14, top = 16, bottom = 22;
      var vals = [];
      minClear.forEach(function (c) { if (num(c)) { vals.push(c); } });
      pairs.forEach(function (p) { (p.segment_min || []).forEach(function (c) { if (num(c)) { vals.push(c); } }); });
      g.font = '11px sans-serif'; g.fillStyle = '#444'; g.textBaseline = 'top'; g.textAlign = 'left';
      g.fillText('minimum exact clearance over all pairs (per knot: line, between knots: dots)', left, 2);
      if (!vals.length) {
        g.textAlign = 'center'; g.textBaseline = 'middle'; g.fillText('no clearances in the report', w / 2, h / 2);
        return;
      }
      var lo = Math.min(0, Math.min.apply(null, vals)), hi = Math.max(0, Math.max.apply(null, vals));
      if (hi - lo < 1e-9) { hi = lo + 1e-3; }
      var pad = 0.08 * (hi - lo); lo -= pad; hi += pad;
      function X(k) { return left + (w - left - right) * (K > 1 ? k / (K - 1) : 0.5); }
      function Y(c) { return top + (h - top - bottom) * (hi - c) / (hi - lo); }
      var step = niceStep(hi - lo, 4);
      g.strokeStyle = '#eee'; g.fillStyle = '#555'; g.textAlign = 'right'; g.textBaseline = 'middle';
      ticks(lo, hi, step).forEach(function (c) {
        var y = Y(c);
        g.beginPath(); g.moveTo(left, y); g.lineTo(w - right, y); g.stroke();
        g.fillText(Math.abs(step) < 0.01 ? (c * 1000).toFixed(1) + ' mm' : (c * 100).toFixed(Math.max(0, -Math.floor(Math.log10(step * 100)))) + ' cm', left - 6, y);
      });
      g.strokeStyle = '#c62828'; g.setLineDash([4, 3]);
      g.beginPath(); g.moveTo(left, Y(0)); g.lineTo(w - right, Y(0)); g.stroke(); g.setLineDash([]);
      // segment minima (between knots k and k+1, drawn at k + 1/2)
      var segMin = [];
      for (var s = 0; s < K - 1; s++) {
        var m = Infinity;
        pairs.forEach(function (p) { var c = p.segment_min ? p.segment_min[s] : undefined; if (num(c)) { m = Math.min(m, c); } });
        segMin.push(m === Infinity ? NaN : m);
      }
      segMin.forEach(function (c, s) {
        if (!num(c)) { return; }
        g.fillStyle = CLASS_COLOR[clearClass(c)];
        g.beginPath(); g.arc(X(s + 0.5), Y(c), 2, 0, 2 * Math.PI); g.fill();
      });
      if (st.selected >= 0) {
        var sp = pairs[st.selected];
        g.strokeStyle = 'rgba(242,176,30,0.95)'; g.lineWidth = 2; g.beginPath();
        var started = false;
        (sp.clearance || []).forEach(function (c, k) {
          if (!num(c)) { return; }
          if (!started) { g.moveTo(X(k), Y(c)); started = true; } else { g.lineTo(X(k), Y(c)); }
        });
        g.stroke(); g.lineWidth = 1;
      }
      g.strokeStyle = '#222'; g.lineWidth = 1.6; g.beginPath();
      var first = true;
      minClear.forEach(function (c, k) {
        if (!num(c)) { first = true; return; }
        if (first) { g.moveTo(X(k), Y(c)); first = false; } else { g.lineTo(X(k), Y(c)); }
      });
      g.stroke(); g.lineWidth = 1;
      minClear.forEach(function (c, k) {
        if (!num(c)) { return; }
        g.fillStyle = CLASS_COLOR[clearClass(c)];
        g.beginPath(); g.arc(X(k), Y(c), 2.6, 0, 2 * Math.PI); g.fill();
      });
      var xk = X(st.knot);
      g.strokeStyle = 'rgba(31,119,180,0.9)'; g.lineWidth = 2;
      g.beginPath(); g.moveTo(xk, top - 4); g.lineTo(xk, h - bottom + 4); g.stroke(); g.lineWidth = 1;
      g.fillStyle = '#555'; g.textAlign = 'center'; g.textBaseline = 'top';
      var kstep = Math.max(1, Math.round(niceStep(K, 10)));
      for (var k = 0; k < K; k += kstep) { g.fillText(String(k), X(k), h - bottom + 6); }
      cv.onclick = function (e) {
        var r = cv.getBoundingClientRect();
        var k = Math.round((e.clientX - r.left - left) / Math.max(1, w - left - right) * (K - 1));
        setKnot(k);
      };
    }
    function updateText() {
      document.getElementById('knot-label').textContent = 'knot ' + st.knot + ' / ' + (K - 1);
      var c = minClear[st.knot], worst = '';
      pairs.forEach(function (p) { if (num(p.clearance[st.knot]) && p.clearance[st.knot] === c) { worst = p.name; } });
      var cl = document.getElementById('clear-label');
      cl.textContent = pairs.length ? 'min clearance ' + fmtLen(c) + (worst ? ' (' + worst + ')' : '') : 'no pairs';
      cl.style.color = CLASS_COLOR[clearClass(c)];
      pairs.forEach(function (p, i) {
        var cells = rows[i];
        var ck = p.clearance ? p.clearance[st.knot] : undefined;
        var pk = p.phi ? p.phi[st.knot] : undefined;
        cells[1].textContent = fmtLen(ck); cells[1].className = clearClass(ck);
        cells[2].textContent = fmtLen(pk); cells[2].className = 'phi';
        cells[0].parentNode.classList.toggle('selected', st.selected === i);
      });
    }
    var update = function () {
      updateText();
      var n = render();
      renderPlot();
      return n;
    };
    // the page's state from its address: viewer.html#knot=12&smooth=1 ...
    function hashParams() {
      var out = {};
      (window.location.hash || '').replace(/^#/, '').split('&').forEach(function (kv) {
        if (!kv) { return; }
        var i = kv.indexOf('=');
        out[decodeURIComponent(i < 0 ? kv : kv.slice(0, i))] = i < 0 ? '1' : decodeURIComponent(kv.slice(i + 1));
      });
      return out;
    }
    var params = hashParams();
    function flag(name, current) { return name in params ? params[name] !== '0' : current; }
    if ('az' in params && isFinite(parseFloat(params.az))) { st.az = parseFloat(params.az) * Math.PI / 180; }
    if ('el' in params && isFinite(parseFloat(params.el))) { st.el = parseFloat(params.el) * Math.PI / 180; }
    if ('zoom' in params && parseFloat(params.zoom) > 0) { st.zoom = parseFloat(params.zoom); }
    st.exact = flag('exact', st.exact);
    st.smooth = flag('smooth', st.smooth) && hasSmooth;
    st.path = flag('path', st.path);
    st.names = flag('names', st.names);
    if ('pair' in params) { var pi = parseInt(params.pair, 10); st.selected = pi >= 0 && pi < pairs.length ? pi : -1; }
    document.getElementById('show-exact').checked = st.exact;
    smoothBox.checked = st.smooth;
    document.getElementById('show-path').checked = st.path;
    document.getElementById('show-names').checked = st.names;
    if ('knot' in params) { st.knot = Math.max(0, Math.min(K - 1, parseInt(params.knot, 10) || 0)); slider.value = String(st.knot); }

    var lastDrawn = 0;
    var baseUpdate = update;
    update = function () {
      lastDrawn = baseUpdate();
      document.body.setAttribute('data-knot', String(st.knot));
      setStatus(lastDrawn > 0 ? 'ok' : 'empty', (lastDrawn > 0 ? 'ok: ' : 'nothing drawn: ') + lastDrawn +
        ' polygons drawn at knot ' + st.knot + ' of ' + K + ' knots, ' + bodies.length + ' bodies');
      return lastDrawn;
    };
    update();

    // #selftest: drive the controls with synthetic events, as a person
    // would, and record what did not react (data-selftest on <body>)
    function selfTest() {
      var errs = [];
      function pointer(type, x, y) {
        canvas.dispatchEvent(new PointerEvent(type, { clientX: x, clientY: y, button: 0, pointerId: 1, bubbles: true }));
      }
      var az0 = st.az, el0 = st.el;
      pointer('pointerdown', 300, 300); pointer('pointermove', 360, 330); pointer('pointerup', 360, 330);
      if (!(Math.abs(st.az - az0) > 0.1 && Math.abs(st.el - el0) > 0.05)) { errs.push('dragging did not orbit'); }
      var zoom0 = st.zoom;
      canvas.dispatchEvent(new WheelEvent('wheel', { deltaY: -300, bubbles: true, cancelable: true }));
      if (!(st.zoom > zoom0)) { errs.push('the wheel did not zoom'); }
      canvas.dispatchEvent(new MouseEvent('dblclick', { bubbles: true }));
      if (st.zoom !== 1 || st.az !== data.camera.azimuth) { errs.push('double-click did not reset the view'); }
      slider.value = String(Math.min(K - 1, 2));
      slider.dispatchEvent(new Event('input', { bubbles: true }));
      if (st.knot !== Math.min(K - 1, 2)) { errs.push('the slider did not move the knot'); }
      document.dispatchEvent(new KeyboardEvent('keydown', { key: 'ArrowRight', bubbles: true }));
      if (st.knot !== Math.min(K - 1, 3)) { errs.push('the right arrow did not step'); }
      if (hasSmooth) {
        var before = lastDrawn;
        smoothBox.click();
        if (!st.smooth || !(lastDrawn > before)) { errs.push('the smoothed sets did not appear'); }
        smoothBox.click();
      }
      if (rows.length) {
        rows[0][0].parentNode.click();
        if (st.selected !== 0) { errs.push('clicking a pair did not select it'); }
        rows[0][0].parentNode.click();
      }
      setKnot(0);
      playBtn.click();
      if (!st.playing) { errs.push('play did not start'); }
      document.body.setAttribute('data-selftest', errs.length ? 'fail: ' + errs.join('; ') : 'pass');
    }
    if (params.selftest) { selfTest(); }
    else if (flag('play', false)) { setPlaying(true); }
  }

  try {
    main();
  } catch (e) {
    setStatus('error', 'script error: ' + (e && e.message ? e.message : String(e)));
    if (window.console) { console.error('mott viewer: ' + (e && e.stack ? e.stack : e)); }
  }
})();
