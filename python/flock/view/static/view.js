// flock-view's page: the frames of the server (python/flock/view/server.py) over a WebSocket, a
// canvas map in the flock's frame and one card per follower. Every number shown is the server's
// (decoded from the LCM messages); g(z) is the follower's own cost_g, never recomputed here.
"use strict";
(function () {
  const TRAIL = 600, G_HISTORY = 300, EVENTS = 300, CARD_MS = 100, TITLE_PX = 32;
  const LEADER = "#0039a6", TARGET = "#c00000";
  const PALETTE = ["#d35400", "#007a33", "#7b2cbf", "#8b4513", "#00838f", "#b8860b", "#c2185b", "#37474f"];
  const MODE_CLASS = { FLOCK: "ok", STARTING: "neutral", OUT_OF_GRID: "warn", LEADER_STALE: "bad", NO_OWN_STATE: "bad" };
  const BRIDGE_CLASS = { COMMANDING: "ok", RELEASED: "warn", STANDBY: "neutral", ENGAGING: "warn", NO_LINK: "bad" };
  const $ = (id) => document.getElementById(id);
  const deg = (r) => (r === null || r === undefined ? "-" : (r * 180 / Math.PI).toFixed(1) + "\u00b0");
  const latlon = (ll) => Math.abs(ll[0]).toFixed(6) + "\u00b0" + (ll[0] >= 0 ? "N" : "S") + " " +
    Math.abs(ll[1]).toFixed(6) + "\u00b0" + (ll[1] >= 0 ? "E" : "W");
  const fixed = (v, n) => (v === null || v === undefined ? "-" : v.toFixed(n));

  let model = emptyModel();
  let lastCards = -Infinity, cardTimer = null;
  let ws = null, drawPending = false, changed = new Set(), allChanged = true, pendingLatency = [], dragging = false, eventsReset = true, lastEvent = -1;
  const stats = { frames: 0, draws: 0, drawnFrames: 0, latency: [], serverLatency: [], screen: {} };

  function emptyModel() {
    return { aircraft: {}, followers: {}, target: null, target_latlon: null, origin: null, target_trail: [], info: null, slots: {}, leader_id: 0,
             annulus: null, events: [], counts: {}, bad: {}, unknown_names: [], constants: {}, player: {},
             skipped: 0, tick: null };
  }
  function capped(list, add, cap) {
    for (const p of add) list.push(p);
    if (list.length > cap) list.splice(0, list.length - cap);
    return list;
  }
  function name(type, group, value) {
    const g = ((model.constants[type] || {})[group]) || {};
    return g[value] !== undefined ? g[value] : String(value);
  }
  function colour(id) {
    if (Number(id) === model.leader_id) return LEADER;
    const ids = Object.keys(model.aircraft).map(Number).filter((i) => i !== model.leader_id).sort((a, b) => a - b);
    const k = ids.indexOf(Number(id));
    return PALETTE[(k < 0 ? Number(id) : k) % PALETTE.length];
  }

  // ------------------------------------------------------------------ frames

  function apply(frame) {
    stats.frames++;
    if (frame.type === "full") {
      model = Object.assign(emptyModel(), frame);
      eventsReset = true; allChanged = true;
      if (!model.constants) model.constants = {};
    } else {
      for (const [id, a] of Object.entries(frame.aircraft)) {
        const old = model.aircraft[id];
        if (!old) allChanged = true;  // a new aircraft: the colours by id order may move
        const trail = old ? capped(old.trail, a.trail, TRAIL) : a.trail.slice(-TRAIL);
        model.aircraft[id] = Object.assign({}, a, { trail: trail });
      }
      for (const [id, f] of Object.entries(frame.followers)) {
        const old = model.followers[id];
        const g = old ? capped(old.g, f.g, G_HISTORY) : f.g.slice(-G_HISTORY);
        model.followers[id] = Object.assign({}, f, { g: g });
      }
      if ("target" in frame) {
        model.target = frame.target;
        capped(model.target_trail, frame.target_trail, TRAIL);
      }
      for (const k of ["info", "slots", "leader_id", "annulus", "tick", "origin", "target_latlon"]) if (k in frame) model[k] = frame[k];
      model.counts = frame.counts; model.bad = frame.bad; model.unknown_names = frame.unknown_names;
    }
    if (frame.type !== "full") {
      capped(model.events, frame.events, EVENTS);
      for (const id of Object.keys(frame.followers)) changed.add(id);
      for (const id of Object.keys(frame.aircraft)) changed.add(id);
      if ("leader_id" in frame) allChanged = true;
    }
    model.player = frame.player; model.skipped = frame.skipped;
    if (model.player.mode === "live") {
      for (const a of Object.values(frame.aircraft)) {
        if (a.state) { pendingLatency.push(a.state.utime); stats.serverLatency.push((frame.sent_us - a.state.utime) / 1000); }
      }
    }
    if (!drawPending) { drawPending = true; requestAnimationFrame(draw); }
  }

  function connect() {
    ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
    ws.onopen = () => setPill($("conn"), "connected", "ok");
    ws.onmessage = (ev) => apply(JSON.parse(ev.data));
    ws.onclose = () => { setPill($("conn"), "disconnected: retrying", "bad"); setTimeout(connect, 1000); };
  }
  function send(obj) { if (ws && ws.readyState === 1) ws.send(JSON.stringify(obj)); }
  function setPill(el, text, cls) { el.textContent = text; el.className = "pill " + cls; }

  // ------------------------------------------------------------------ map

  function transform(w, h) {
    const pts = [];
    for (const a of Object.values(model.aircraft)) if (a.state) pts.push([a.state.x_m, a.state.y_m]);
    if (model.target) pts.push([model.target.x_m, model.target.y_m]);
    const leader = model.aircraft[model.leader_id];
    const r = model.annulus ? model.annulus[1] : 0;
    if (leader && leader.state) {
      pts.push([leader.state.x_m - r, leader.state.y_m - r], [leader.state.x_m + r, leader.state.y_m + r]);
    }
    if (!pts.length) pts.push([0, 0]);
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const [x, y] of pts) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
    const span = Math.max(x1 - x0, y1 - y0, 200) * 1.25;
    const top = TITLE_PX, s = Math.min(w, h - top) / span;  // below the title strip
    const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    return { s: s, x: (x) => w / 2 + (x - cx) * s, y: (y) => top + (h - top) / 2 - (y - cy) * s, cx: cx, cy: cy, span: span };
  }

  function grid(ctx, T, w, h) {
    const raw = T.span / 6, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((v) => v >= raw);
    ctx.strokeStyle = "#c8c8c8"; ctx.lineWidth = 1; ctx.fillStyle = "#555"; ctx.font = "14px sans-serif";
    const xa = Math.floor((T.cx - T.span) / step) * step, ya = Math.floor((T.cy - T.span) / step) * step;
    for (let x = xa; x < T.cx + T.span; x += step) {
      const px = T.x(x); if (px < 0 || px > w) continue;
      ctx.beginPath(); ctx.moveTo(px, 0); ctx.lineTo(px, h); ctx.stroke(); ctx.fillText(x.toFixed(0), px + 3, h - 6);
    }
    for (let y = ya; y < T.cy + T.span; y += step) {
      const py = T.y(y); if (py < 0 || py > h) continue;
      ctx.beginPath(); ctx.moveTo(0, py); ctx.lineTo(w, py); ctx.stroke(); ctx.fillText(y.toFixed(0), 4, py - 3);
    }
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, TITLE_PX);
    ctx.fillStyle = "#000"; ctx.font = "bold 16px sans-serif";
    ctx.fillText("N \u2191   grid " + step + " m, east / north in the flock's frame" +
      (model.origin ? ", origin " + latlon(model.origin.split(",").map(Number)) : ""), 10, 22);
  }

  function annulus(ctx, T) {
    const leader = model.aircraft[model.leader_id];
    if (!leader || !leader.state || !model.annulus) return;
    const lx = T.x(leader.state.x_m), ly = T.y(leader.state.y_m);
    const [a, b] = model.annulus;
    ctx.fillStyle = "rgba(0, 57, 166, 0.10)";
    ctx.beginPath(); ctx.arc(lx, ly, b * T.s, 0, 2 * Math.PI); ctx.arc(lx, ly, a * T.s, 0, 2 * Math.PI, true); ctx.fill();
    ctx.strokeStyle = LEADER; ctx.lineWidth = 2; ctx.setLineDash([8, 6]);
    for (const r of [a, b]) { ctx.beginPath(); ctx.arc(lx, ly, r * T.s, 0, 2 * Math.PI); ctx.stroke(); }
    ctx.setLineDash([]);
    const psi = leader.state.heading_rad || 0;
    for (const [id, slot] of Object.entries(model.slots || {})) {
      if (!slot.width_rad) continue;
      const mid = psi + slot.bearing_rad, half = slot.width_rad / 2;  // counter-clockwise, world frame
      ctx.fillStyle = colour(id) + "55"; ctx.strokeStyle = colour(id); ctx.lineWidth = 3;
      ctx.beginPath();
      ctx.arc(lx, ly, b * T.s, -(mid + half), -(mid - half));
      ctx.arc(lx, ly, a * T.s, -(mid - half), -(mid + half), true);
      ctx.closePath(); ctx.fill(); ctx.stroke();
    }
  }

  function trail(ctx, T, pts, col) {
    if (pts.length < 2) return;
    ctx.strokeStyle = col; ctx.lineWidth = 2.5; ctx.globalAlpha = 0.7;
    ctx.beginPath(); ctx.moveTo(T.x(pts[0][0]), T.y(pts[0][1]));
    for (const p of pts) ctx.lineTo(T.x(p[0]), T.y(p[1]));
    ctx.stroke(); ctx.globalAlpha = 1;
  }

  function plane(ctx, px, py, psi, col, label) {
    const c = Math.cos(psi), s = -Math.sin(psi), L = 16;
    ctx.fillStyle = col; ctx.strokeStyle = "#000"; ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(px + c * L * 1.4, py + s * L * 1.4);
    ctx.lineTo(px - c * L * 0.8 - s * L * 0.8, py - s * L * 0.8 + c * L * 0.8);
    ctx.lineTo(px - c * L * 0.4, py - s * L * 0.4);
    ctx.lineTo(px - c * L * 0.8 + s * L * 0.8, py - s * L * 0.8 - c * L * 0.8);
    ctx.closePath(); ctx.fill(); ctx.stroke();
    ctx.beginPath(); ctx.arc(px, py, 4, 0, 2 * Math.PI); ctx.fill();
    ctx.font = "bold 17px sans-serif"; ctx.lineWidth = 4; ctx.strokeStyle = "#fff";
    ctx.strokeText(label, px + 14, py - 14); ctx.fillStyle = "#000"; ctx.fillText(label, px + 14, py - 14);
  }

  function drawMap() {
    // Drawn in CSS pixels on a canvas of device pixels: sharp, and the type stays large on HiDPI screens.
    const canvas = $("map"), box = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, box.width), h = Math.max(1, box.height);
    const dw = Math.round(w * dpr), dh = Math.round(h * dpr);
    if (canvas.width !== dw || canvas.height !== dh) { canvas.width = dw; canvas.height = dh; }
    const ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0); ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
    const T = transform(w, h);
    grid(ctx, T, w, h);
    annulus(ctx, T);
    trail(ctx, T, model.target_trail, TARGET);
    for (const [id, a] of Object.entries(model.aircraft)) trail(ctx, T, a.trail, colour(id));
    stats.screen = {};
    if (model.target) {
      const px = T.x(model.target.x_m), py = T.y(model.target.y_m);
      ctx.fillStyle = TARGET; ctx.strokeStyle = "#000"; ctx.lineWidth = 2;
      ctx.fillRect(px - 9, py - 9, 18, 18); ctx.strokeRect(px - 9, py - 9, 18, 18);
      ctx.font = "bold 17px sans-serif"; ctx.fillStyle = "#000"; ctx.fillText("target", px + 13, py + 20);
      stats.screen.target = [px, py];
    }
    for (const [id, a] of Object.entries(model.aircraft)) {
      if (!a.state) continue;
      const px = T.x(a.state.x_m), py = T.y(a.state.y_m);
      const label = (Number(id) === model.leader_id ? "leader " : "") + id;
      plane(ctx, px, py, a.state.heading_rad || 0, colour(id), label);
      stats.screen[id] = [px, py];
    }
    const items = [["leader", LEADER], ["target", TARGET]];
    for (const id of Object.keys(model.followers)) items.push(["follower " + id, colour(id)]);
    $("legend").innerHTML = items.map(([t, c]) => '<span style="color:' + c + '">\u25a0</span> ' + t).join(" &nbsp; ") +
      (model.annulus ? " &nbsp; annulus " + model.annulus[0].toFixed(0) + "\u2013" + model.annulus[1].toFixed(0) + " m" : "");
  }

  // ------------------------------------------------------------------ cards

  function rejections(type, list) {
    if (!list) return "-";
    const parts = [];
    list.forEach((n, i) => { if (n) parts.push(name(type, "REJECT", i) + " " + n); });
    return parts.length ? parts.join(", ") : "none";
  }

  function card(id) {
    let el = $("card-" + id);
    if (!el) {
      el = document.createElement("div");
      el.className = "card"; el.id = "card-" + id;
      el.innerHTML = '<div class="title"><span class="name"></span><span class="mode pill"></span></div>' +
        "<table></table><canvas></canvas>";
      $("followers").appendChild(el);
    }
    return el;
  }

  function rows(f, a) {
    const c = f.cmd, sec = f.security, br = f.bridge;
    const r = [];
    r.push(["controller", c ? name("roll_command_t", "CONTROLLER", c.controller) : "-"]);
    r.push(["roll cmd / roll", (c ? deg(c.roll_cmd_rad) : "-") + " / " + (a && a.state ? deg(a.state.roll_rad) : "-")]);
    r.push(["g(z)", c && c.cost_g !== null && c.cost_g >= 0 ? c.cost_g.toFixed(1) + " m" : "unknown"]);
    r.push(["leader data age", c && c.leader_age_us !== null && c.leader_age_us >= 0 ? (c.leader_age_us / 1e6).toFixed(1) + " s" : "-"]);
    r.push(["refused (checks)", c ? c.n_rejected + ": " + rejections("roll_command_t", c.rejected) + (c.n_stale ? "; stale decisions " + c.n_stale : "") : "-"]);
    if (sec) {
      r.push(["signing", sec.signing ? "ON, " + sec.n_signed_ok + " signed ok" : "off, " + sec.n_unsigned_ok + " unsigned accepted"]);
      r.push(["refused (auth)", sec.n_rejected + ": " + rejections("security_status_t", sec.rejected)]);
    } else {
      r.push(["signing", "no status"]);
    }
    if (br) {
      const st = name("bridge_status_t", "STATE", br.state);
      r.push(["bridge", '<span class="pill ' + (BRIDGE_CLASS[st] || "neutral") + '">' + st + "</span> " +
        name("bridge_status_t", "REASON", br.reason) + (br.text ? " \u2014 " + escapeHtml(br.text) : "")]);
    } else {
      r.push(["bridge", "no bridge status"]);
    }
    if (a && a.state) r.push(["position", fixed(a.state.x_m, 1) + " E, " + fixed(a.state.y_m, 1) + " N, " + fixed(a.state.altitude_m, 0) + " m" + (a.signed ? " (signed)" : "")]);
    if (a && a.latlon) r.push(["lat, lon", latlon(a.latlon)]);
    return r.map(([k, v]) => "<tr><td>" + k + '</td><td class="num">' + v + "</td></tr>").join("");
  }

  function escapeHtml(s) {
    return String(s).replace(/[&<>"]/g, (ch) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[ch]));
  }

  function sparkline(canvas, g, col) {
    const box = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(box.width * dpr)), h = Math.max(1, Math.round(box.height * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    const ctx = canvas.getContext("2d");
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
    const vals = g.map((p) => p[1]).filter((v) => v !== null);
    const top = Math.max(40, ...vals) * 1.05;
    ctx.strokeStyle = "#999"; ctx.setLineDash([4, 4]); ctx.beginPath();
    ctx.moveTo(0, h - 40 / top * h); ctx.lineTo(w, h - 40 / top * h); ctx.stroke(); ctx.setLineDash([]);
    ctx.strokeStyle = col; ctx.lineWidth = 2.5 * dpr; ctx.beginPath();
    let started = false;
    g.forEach((p, i) => {
      if (p[1] === null) { started = false; return; }
      const x = g.length > 1 ? i / (g.length - 1) * w : w, y = h - p[1] / top * h;
      if (started) ctx.lineTo(x, y); else { ctx.moveTo(x, y); started = true; }
    });
    ctx.stroke();
    if (vals.length === 1) { ctx.fillStyle = col; ctx.beginPath(); ctx.arc(w - 4 * dpr, h - vals[0] / top * h, 3 * dpr, 0, 2 * Math.PI); ctx.fill(); }
    ctx.fillStyle = "#000"; ctx.font = (13 * dpr) + "px sans-serif";
    ctx.fillText("g(z), last " + g.length + (g.length === 1 ? " decision" : " decisions") + "; dashed 40 m; top " +
      top.toFixed(0) + " m", 4, 14 * dpr);
  }

  function drawCards() {
    const ids = Object.keys(model.followers).sort((a, b) => a - b);
    for (const el of Array.from($("followers").children)) {
      if (!(el.id.slice(5) in model.followers)) el.remove();
    }
    for (const id of ids) {
      if (!allChanged && !changed.has(id)) continue;  // only the cards whose data changed
      const f = model.followers[id], a = model.aircraft[id], el = card(id);
      el.style.borderLeftColor = colour(id);
      el.querySelector(".name").textContent = "Follower " + id;
      const mode = f.cmd ? name("roll_command_t", "MODE", f.cmd.mode) : "no command";
      setPill(el.querySelector(".title > span:last-child"), mode, MODE_CLASS[mode] || "neutral");
      el.querySelector("table").innerHTML = rows(f, a);
      sparkline(el.querySelector("canvas"), f.g, colour(id));
    }
    if (!ids.length) $("followers").textContent = "";
    changed.clear(); allChanged = false;
  }

  function drawEvents() {
    const list = $("events");
    if (eventsReset) { list.textContent = ""; lastEvent = -1; eventsReset = false; }
    for (const e of model.events) {
      if (e.n <= lastEvent) continue;
      lastEvent = e.n;
      const li = document.createElement("li");
      const kind = e.kind === null ? "flock-view" : name("bench_event_t", "KIND", e.kind);
      li.className = e.kind === null ? "own" : (kind === "RUN_START" || kind === "RUN_END" ? "" : "fault");
      const t0 = model.info ? model.info.utime : (model.player.mode === "log" ? model.player.t0 : null);
      const when = e.utime !== null && t0 !== null ? "t " + ((e.utime - t0) / 1e6).toFixed(1) + " s, " : "";
      li.textContent = when + (e.step !== null ? "step " + e.step + " " : "") + kind +
        (e.aircraft_id >= 0 ? " [" + e.aircraft_id + "]" : "") + ": " + e.text;
      list.insertBefore(li, list.firstChild);
    }
    while (list.children.length > EVENTS) list.removeChild(list.lastChild);
  }

  // ------------------------------------------------------------------ header and player

  function drawHeader() {
    const p = model.player || {}, c = model.counts || {};
    $("source").textContent = p.mode === "log" ? "log" : "live " + (p.url || "");
    const tick = model.tick;
    const t0 = p.mode === "log" ? p.t0 : (model.info ? model.info.utime : null);
    $("clock").textContent = tick ? "step " + tick.step + (t0 !== null && t0 !== undefined ? ", t " + ((tick.utime - t0) / 1e6).toFixed(1) + " s" : "") : "";
    const bad = Object.entries(model.bad || {}).map(([ch, b]) => ch + ": " + b.undecodable + " undecodable, " + b.implausible + " implausible").join("\n");
    $("counts").innerHTML = "messages " + (c.messages || 0) +
      ' &middot; <span class="pill ' + (c.undecodable ? "bad" : "neutral") + '" title="' + escapeHtml(bad) + '">undecodable ' + (c.undecodable || 0) + "</span>" +
      " &middot; implausible " + (c.implausible || 0) +
      ' &middot; <span title="' + escapeHtml((model.unknown_names || []).join("\n")) + '">unknown channels ' + (c.unknown || 0) + "</span>" +
      " &middot; coalesced " + (c.coalesced || 0) + " &middot; frames skipped " + (model.skipped || 0);
    const box = $("player");
    box.hidden = p.mode !== "log";
    if (p.mode !== "log") return;
    $("playpause").textContent = p.playing && !p.ended ? "Pause" : "Play";
    const span = Math.max(1, p.t1 - p.t0);
    if (!dragging) $("slider").value = Math.round((p.t - p.t0) / span * 1000);
    $("ptime").textContent = ((p.t - p.t0) / 1e6).toFixed(1) + " s / " + (span / 1e6).toFixed(1) + " s";
    const sp = $("speed");
    if (document.activeElement !== sp && Number(sp.value) !== p.speed) {
      if (![...sp.options].some((o) => Number(o.value) === p.speed)) sp.add(new Option(p.speed + "x", p.speed));
      sp.value = String(p.speed);
    }
    const st = $("pstate");
    if (p.ended) setPill(st, p.problem ? "END: log " + p.problem : "END OF LOG", p.problem ? "bad" : "warn");
    else if (p.problem) setPill(st, (p.playing ? "playing" : "paused") + "; log " + p.problem, "bad");
    else setPill(st, p.playing ? "playing" : "paused", p.playing ? "ok" : "neutral");
  }

  function draw() {
    drawPending = false;
    drawMap(); drawEvents(); drawHeader();
    // The cards (DOM) at most every CARD_MS: with 20 followers at 10 Hz, laying them out at every
    // frame would hold up the map; a change is never left undrawn (the timer draws it).
    const wait = lastCards + CARD_MS - performance.now();
    if (wait <= 0 || allChanged) {
      drawCards(); lastCards = performance.now();
    } else if (cardTimer === null && changed.size) {
      cardTimer = setTimeout(() => { cardTimer = null; drawCards(); lastCards = performance.now(); }, wait);
    }
    stats.draws++;
    stats.drawnFrames = stats.frames;  // the draw shows every frame received so far
    const now = Date.now() * 1000;
    for (const u of pendingLatency) stats.latency.push((now - u) / 1000);
    for (const l of [stats.latency, stats.serverLatency]) if (l.length > 200000) l.splice(0, 100000);
    pendingLatency = [];
  }

  $("playpause").addEventListener("click", () => send({ cmd: model.player.playing && !model.player.ended ? "pause" : "play" }));
  $("speed").addEventListener("change", (e) => send({ cmd: "speed", value: Number(e.target.value) }));
  $("slider").addEventListener("input", (e) => {
    dragging = true;
    const p = model.player;
    send({ cmd: "seek", t: p.t0 + Number(e.target.value) / 1000 * (p.t1 - p.t0) });
  });
  $("slider").addEventListener("change", () => { dragging = false; });
  window.addEventListener("resize", () => { allChanged = true; requestAnimationFrame(draw); });

  // For tests and benchmarks: the model the page draws, where it drew each aircraft (CSS px in
  // the canvas), frame and draw counts, and message-to-draw latencies (ms, live data only; serverLatency:
  // to the server's sending of the frame).
  window.flockView = { get model() { return model; }, stats: stats, send: send };
  connect();
})();
