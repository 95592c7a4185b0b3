// haac monitor: the live view's page (docs/monitor.md); talks only to the server it came from.
"use strict";
(function () {
  const $ = id => document.getElementById(id);
  const S = {
    ws: null, connected: false, hello: null, window_s: 10, chosen: ["S1", "S2"], plots: {}, nodes: {},
    offset: null, latencies: [], draws: 0, updates: 0, last: null, newest: -Infinity, drawPending: false, renderMs: [], lastParam: null, reqId: 0, t_s: 0, recording: false, files: []
  };

  function text(el, s) { el.textContent = s; }

  function connect() {
    const ws = new WebSocket("ws://" + location.host + "/ws");
    S.ws = ws;
    ws.onopen = () => { S.connected = true; $("conn").className = "on"; text($("conn"), "connected"); };
    ws.onclose = () => {
      S.connected = false; $("conn").className = "off"; text($("conn"), "disconnected");
      setTimeout(connect, 1000);
    };
    ws.onmessage = ev => {
      const m = JSON.parse(ev.data);
      if (m.type === "hello") onHello(m);
      else if (m.type === "update") onUpdate(m);
      else if (m.type === "param") onParam(m);
      else if (m.type === "record") onRecord(m);
    };
  }

  function send(obj) { if (S.ws && S.ws.readyState === 1) S.ws.send(JSON.stringify(obj)); }

  function onHello(m) {
    S.hello = m; S.window_s = m.window_s;
    text($("window"), String(m.window_s));
    const box = $("signals");
    box.innerHTML = "";
    for (const sig of m.signals) {
      const l = document.createElement("label");
      const c = document.createElement("input");
      c.type = "checkbox"; c.value = sig.name; c.checked = S.chosen.includes(sig.name);
      c.id = "sig-" + sig.name;
      c.onchange = () => choose();
      l.appendChild(c);
      l.appendChild(document.createTextNode(" " + sig.name + (sig.unit ? " (" + sig.unit + ")" : "")));
      box.appendChild(l);
    }
    const names = $("p-name");
    names.innerHTML = "";
    for (const p of m.params) { const o = document.createElement("option"); o.value = o.textContent = p; names.appendChild(o); }
    choose();
  }

  function choose() {
    S.chosen = Array.from(document.querySelectorAll("#signals input:checked")).map(c => c.value);
    const area = $("plots");
    area.innerHTML = "";
    S.plots = {};
    for (const name of S.chosen) {
      const c = document.createElement("canvas");
      c.id = "plot-" + name;
      area.appendChild(c);
      const unit = (S.hello.signals.find(s => s.name === name) || {}).unit;
      S.plots[name] = new HaacPlot(c, {title: name + (unit ? ", " + unit : ""), xlabel: "t, s", gap: 0.5});
    }
    send({type: "plot", signals: S.chosen});
  }

  // a message only files its samples; the page is drawn once per animation frame (no backlog)
  function onUpdate(m) {
    S.updates++;
    S.t_s = m.t_s;
    const now = performance.now() / 1000;
    if (S.offset === null || now - m.t_s < S.offset) S.offset = now - m.t_s;
    S.nodes = m.nodes;
    S.last = m;
    for (const node in m.series) {
      for (const name in m.series[node]) {
        const p = S.plots[name];
        if (!p) continue;
        const label = "node " + node;
        const s = p.get(label) || p.add(label);
        const [t, v] = m.series[node][name];
        for (let i = 0; i < t.length; i++) { s.t.push(t[i]); s.v.push(v[i]); }
        if (t.length) S.newest = Math.max(S.newest, t[t.length - 1]);
      }
    }
    if (!S.drawPending) { S.drawPending = true; requestAnimationFrame(render); }
  }

  function render() {
    S.drawPending = false;
    const m = S.last, t0 = performance.now();
    drives(m.nodes, m.t_s);
    text($("frames"), m.frames + " frames");
    for (const name in S.plots) {
      const p = S.plots[name];
      p.trim(m.t_s - S.window_s);
      p.xrange = [m.t_s - S.window_s, m.t_s];
      p.draw();
    }
    S.draws++;
    if (isFinite(S.newest)) {
      S.latencies.push(performance.now() / 1000 - S.offset - S.newest);
      if (S.latencies.length > 500) S.latencies.shift();
      S.newest = -Infinity;
    }
    setRecord(m.recording, m.files, m.recorded);
    S.renderMs.push(performance.now() - t0);
    if (S.renderMs.length > 500) S.renderMs.shift();
  }

  // a row per drive, kept; a cell is written only when its text or class changes (no relayout per frame)
  function cell(tr, i, v, cls) {
    const td = tr.cells[i] || tr.insertCell(i);
    const s = v === null || v === undefined ? "" : String(v);
    if (td.textContent !== s) td.textContent = s;
    if (td.className !== (cls || "")) td.className = cls || "";
  }

  function drives(nodes, now) {
    const body = $("drives").tBodies[0];
    for (const tr of Array.from(body.rows)) if (!(tr.id.slice(6) in nodes)) tr.remove();
    for (const n in nodes) {
      const d = nodes[n], h = d.health || {};
      let tr = $("drive-" + n);
      if (!tr) { tr = body.insertRow(); tr.id = "drive-" + n; }
      const v = [n, d.state, d.fault, d.controller, d.uptime_ms === null ? "" : (d.uptime_ms / 1000).toFixed(1) + " s"];
      for (const k of ["CanState", "Tec", "Rec", "BusOffCount", "ErrPassiveCount", "TxDrops", "TorqueDrops", "CtrlOverruns"]) v.push(h[k]);
      v.push(d.rx_bad, d.frames, (now - d.last_seen_s).toFixed(1) + " s ago");
      v.forEach((x, i) => cell(tr, i, x, i === 1 ? "state-" + d.state : i === 2 && d.fault && d.fault !== "None" ? "fault-bad" : ""));
    }
    const sel = $("p-node"), have = Array.from(sel.options).map(o => o.value);
    for (const n in nodes) {
      if (!have.includes(n)) { const o = document.createElement("option"); o.value = o.textContent = n; sel.appendChild(o); }
    }
  }

  function param(op) {
    const req = {type: "param", id: ++S.reqId, op: op, node: Number($("p-node").value),
      name: $("p-name").value, index: Number($("p-index").value)};
    if (op === "set") req.value = Number($("p-value").value);
    const r = $("param-result");
    r.className = ""; text(r, (op === "set" ? "writing " : "reading ") + req.name + "[" + req.index + "] ...");
    send(req);
  }

  function onParam(m) {
    S.lastParam = m;
    const r = $("param-result");
    r.className = m.ok ? "ok" : "refused";
    text(r, m.ok ? "Ack " + m.result + ": " + m.name + "[" + m.index + "] = " + m.value + " (node " + m.node + ", " + m.state + ")"
                 : "Refused: " + m.result + (m.state ? " in state " + m.state : "") + " (" + m.message + ")");
    if (m.ok && m.op === "get") $("p-value").value = String(m.value);
    const li = document.createElement("li");
    li.textContent = r.textContent;
    $("param-log").prepend(li);
  }

  function setRecord(on, files, count) {
    S.recording = on; S.files = files || [];
    const b = $("record");
    b.className = on ? "on" : "";
    text(b, on ? "Stop recording" : "Record");
    text($("record-state"), on ? "recording: " + count + " frames" : (S.files.length ? "wrote " + S.files.join(", ") : ""));
  }

  function onRecord(m) {
    if (m.error) { text($("record-state"), m.error); return; }
    setRecord(m.recording, m.files, m.frames || 0);
  }

  $("p-read").onclick = () => param("get");
  $("p-write").onclick = () => param("set");
  $("record").onclick = () => send({type: "record", on: !S.recording});

  // for tests and the curious: what the page shows, as data
  window.haacMonitor = {
    state: () => {
      const plots = {};
      for (const name in S.plots) {
        const p = S.plots[name];
        plots[name] = {frames: p.frames, series: p.series.map(s => ({name: s.name, points: s.t.length,
          t_last: s.t.length ? s.t[s.t.length - 1] : null, v_last: s.v.length ? s.v[s.v.length - 1] : null}))};
      }
      return {connected: S.connected, updates: S.updates, draws: S.draws, t_s: S.t_s, nodes: S.nodes, plots: plots,
        chosen: S.chosen, lastParam: S.lastParam, paramText: $("param-result").textContent,
        recording: S.recording, files: S.files, latencies: S.latencies.slice(), renderMs: S.renderMs.slice()};
    },
    choose: names => {
      for (const c of document.querySelectorAll("#signals input")) c.checked = names.includes(c.value);
      choose();
    }
  };
  connect();
})();
