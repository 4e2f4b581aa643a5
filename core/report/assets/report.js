// DenseReward report: pages, filters and opens episodes. Plain script (module scripts do not
// load from file://), no network: the data come from data/report.js as window.DR_REPORT.
(function () {
  "use strict";
  var R = window.DR_REPORT;
  if (!R) {
    document.getElementById("gallery-count").textContent = "data/report.js is missing: rewrite the report.";
    return;
  }
  var byIndex = {};
  R.episodes.forEach(function (e) { byIndex[e.i] = e; });
  var state = { source: "", mode: "", phase: "", text: "", page: 0 };
  var worstState = { scorer: R.scorers.length ? R.scorers[0].folder : "", page: 0 };
  var lastOpener = null;

  function el(tag, attrs, children) {
    var n = document.createElement(tag);
    if (attrs) Object.keys(attrs).forEach(function (k) {
      if (k === "text") n.textContent = attrs[k];
      else if (k === "on") Object.keys(attrs.on).forEach(function (ev) { n.addEventListener(ev, attrs.on[ev]); });
      else n.setAttribute(k, attrs[k]);
    });
    (children || []).forEach(function (c) { if (c) n.appendChild(typeof c === "string" ? document.createTextNode(c) : c); });
    return n;
  }
  function demo(e) { return "demo_" + e.i; }
  function faultText(e) { return e.fault ? e.fault.type + " at frame " + e.fault.frame + " (" + e.fault.phase + ")" : "none"; }
  function curveAlt(e, scorer) {
    var phases = e.phases.map(function (p) { return p[0] + " from frame " + p[1]; }).join(", ");
    var evs = e.events.map(function (v) { return v[0] + " at frame " + v[1]; }).join(", ");
    return (scorer ? scorer + " predictions against the label" : "Reward curve") + " of " + demo(e) + " (" + e.mode +
      "). Phases: " + phases + ". Events: " + (evs || "none") + ".";
  }

  // ---- filters ----
  function options(select, values, all) {
    select.appendChild(el("option", { value: "", text: all }));
    values.forEach(function (v) { select.appendChild(el("option", { value: v, text: v })); });
  }
  function distinct(f) {
    var seen = {};
    R.episodes.forEach(function (e) { var v = f(e); if (v !== null && v !== undefined) seen[v] = true; });
    return Object.keys(seen).sort();
  }
  var fSource = document.getElementById("f-source"), fMode = document.getElementById("f-mode");
  var fPhase = document.getElementById("f-phase"), fText = document.getElementById("f-text");
  options(fSource, distinct(function (e) { return e.source; }), "all sources");
  options(fMode, distinct(function (e) { return e.mode; }), "all modes");
  options(fPhase, distinct(function (e) { return e.fault ? e.fault.phase : null; }), "any (or no fault)");
  fPhase.appendChild(el("option", { value: "-", text: "no fault" }));
  function onFilter() {
    state.source = fSource.value; state.mode = fMode.value; state.phase = fPhase.value;
    state.text = fText.value.trim().toLowerCase(); state.page = 0;
    renderGallery();
  }
  [fSource, fMode, fPhase].forEach(function (s) { s.addEventListener("change", onFilter); });
  fText.addEventListener("input", onFilter);

  function matches(e) {
    if (state.source && e.source !== state.source) return false;
    if (state.mode && e.mode !== state.mode) return false;
    if (state.phase === "-" && e.fault) return false;
    if (state.phase && state.phase !== "-" && (!e.fault || e.fault.phase !== state.phase)) return false;
    if (state.text && e.instruction.toLowerCase().indexOf(state.text) < 0) return false;
    return true;
  }

  // ---- pager ----
  function pager(nav, page, pages, go) {
    nav.textContent = "";
    if (pages <= 1) return;
    nav.appendChild(el("button", { type: "button", "aria-label": "previous page", on: { click: function () { go(page - 1); } } }, ["\u2190 previous"]));
    if (page === 0) nav.lastChild.disabled = true;
    nav.appendChild(el("span", { text: "page " + (page + 1) + " of " + pages }));
    nav.appendChild(el("button", { type: "button", "aria-label": "next page", on: { click: function () { go(page + 1); } } }, ["next \u2192"]));
    if (page >= pages - 1) nav.lastChild.disabled = true;
  }

  // ---- gallery ----
  function card(e) {
    var open = el("button", { type: "button", "class": "open", "data-index": e.i, on: { click: function (ev) { lastOpener = ev.currentTarget; openDetail(e.i); } } }, ["Details"]);
    var media = e.video
      ? el("video", { src: "videos/" + demo(e) + ".mp4", controls: "", preload: "metadata", muted: "", "aria-label": "preview video of " + demo(e) })
      : el("p", { "class": "novideo", text: "no preview video (generated with --no-previews)" });
    return el("article", { "class": "card", "data-index": e.i, "data-mode": e.mode, "data-source": e.source, "aria-label": demo(e) + ", " + e.mode }, [
      el("h3", null, [el("span", { text: demo(e) }), el("span", { "class": "tag" + (e.fault ? " fault" : ""), text: e.mode })]),
      media,
      el("img", { src: "curves/" + demo(e) + ".svg", loading: "lazy", width: R.plot.width, height: 220, alt: curveAlt(e) }),
      el("p", { "class": "instr", text: "\u201c" + e.instruction + "\u201d" }),
      el("dl", { "class": "meta" }, [
        el("dt", { text: "seed" }), el("dd", { text: String(e.seed) }),
        el("dt", { text: "source" }), el("dd", { text: e.source }),
        el("dt", { text: "frames" }), el("dd", { text: e.frames + " (" + (e.frames / R.fps).toFixed(1) + " s)" }),
        el("dt", { text: "fault" }), el("dd", { text: faultText(e) })
      ]),
      open
    ]);
  }
  function renderGallery() {
    var list = R.episodes.filter(matches);
    var pages = Math.max(1, Math.ceil(list.length / R.page_size));
    state.page = Math.min(state.page, pages - 1);
    var shown = list.slice(state.page * R.page_size, (state.page + 1) * R.page_size);
    var cards = document.getElementById("cards");
    cards.textContent = "";
    var frag = document.createDocumentFragment();
    shown.forEach(function (e) { frag.appendChild(card(e)); });
    cards.appendChild(frag);
    document.getElementById("gallery-count").textContent = list.length + " of " + R.episodes.length + " episodes" +
      (list.length ? ", showing " + (state.page * R.page_size + 1) + "\u2013" + (state.page * R.page_size + shown.length) : "");
    function go(p) { state.page = p; renderGallery(); document.getElementById("gallery-h").scrollIntoView(); }
    pager(document.getElementById("gallery-pager"), state.page, pages, go);
    pager(document.getElementById("gallery-pager-top"), state.page, pages, go);
  }

  // ---- episode detail ----
  var detail = document.getElementById("detail");
  function closeDetail() {
    detail.hidden = true;
    detail.textContent = "";
    if (location.hash.indexOf("#episode=") === 0) history.replaceState(null, "", location.pathname + location.search);
    if (lastOpener && document.body.contains(lastOpener)) lastOpener.focus();
  }
  function plotWithCursor(src, alt, video, frames) {
    var img = el("img", { src: src, alt: alt, width: R.plot.width, height: 220 });
    var cursor = el("div", { "class": "cursor", "aria-hidden": "true" });
    var box = el("div", { "class": "plot" }, [img, cursor]);
    function place() {
      var t = video ? video.currentTime : 0;
      var frame = Math.min(frames - 1, Math.floor(t * R.fps));
      var s = img.clientWidth / R.plot.width;
      var x = (R.plot.left + (R.plot.width - R.plot.left - R.plot.right) * frame / Math.max(frames - 1, 1)) * s;
      cursor.style.left = x + "px";
    }
    if (video) {
      video.addEventListener("timeupdate", place);
      video.addEventListener("seeked", place);
    }
    img.addEventListener("load", place);
    window.addEventListener("resize", place);
    return box;
  }
  function openDetail(i) {
    var e = byIndex[i];
    if (!e) return;
    if (location.hash !== "#episode=" + i) history.replaceState(null, "", "#episode=" + i);
    detail.textContent = "";
    var video = e.video ? el("video", { src: "videos/" + demo(e) + ".mp4", controls: "", preload: "auto", muted: "", id: "detail-video", "aria-label": "preview video of " + demo(e) }) : null;
    var rows = e.events.map(function (v) {
      var jump = el("button", { type: "button", on: { click: function () { if (video) { video.currentTime = (v[1] + 0.5) / R.fps; video.focus(); } } } }, ["go to"]);
      if (!video) jump.disabled = true;
      var fault = e.fault && v[0] === e.fault.type && v[1] === e.fault.frame;
      return el("tr", { "class": fault ? "fault" : "" }, [el("td", { text: v[0] + (fault ? " (fault)" : "") }), el("td", { text: String(v[1]) }),
        el("td", { text: (v[1] / R.fps).toFixed(2) + " s" }), el("td", { text: v[2] || "" }), el("td", null, [jump])]);
    });
    var scorerPlots = R.scorers.filter(function (s) { return e.scores[s.folder]; }).map(function (s) {
      var sc = e.scores[s.folder];
      return el("figure", null, [
        plotWithCursor("curves/" + s.folder + "/" + demo(e) + ".svg", curveAlt(e, s.folder), video, e.frames),
        el("figcaption", { text: s.folder + ": MAE " + (sc[0] === null ? "\u2013" : sc[0].toFixed(3)) + ", Pearson r " + (sc[1] === null ? "\u2013" : sc[1].toFixed(3)) })
      ]);
    });
    var panel = el("div", { "class": "panel", role: "dialog", "aria-modal": "true", "aria-labelledby": "detail-h" }, [
      el("div", { "class": "head" }, [
        el("h2", { id: "detail-h", tabindex: "-1", text: demo(e) + " \u00b7 " + e.mode + " \u00b7 " + e.source }),
        el("button", { type: "button", id: "detail-close", on: { click: closeDetail } }, ["Close (Esc)"])
      ]),
      el("p", { "class": "instr", text: "\u201c" + e.instruction + "\u201d" }),
      el("dl", { "class": "meta" }, [
        el("dt", { text: "seed" }), el("dd", { text: String(e.seed) }),
        el("dt", { text: "object / container" }), el("dd", { text: e.object + " / " + e.container }),
        el("dt", { text: "frames" }), el("dd", { text: e.frames + " at " + R.fps + " Hz" }),
        el("dt", { text: "fault" }), el("dd", { text: faultText(e) })
      ]),
      el("div", { "class": "media" }, [
        video || el("p", { "class": "novideo", text: "no preview video" }),
        plotWithCursor("curves/" + demo(e) + ".svg", curveAlt(e), video, e.frames)
      ]),
      el("table", { "class": "events" }, [
        el("caption", { text: "Events" }),
        el("thead", null, [el("tr", null, ["event", "frame", "time", "detail", ""].map(function (h) { return el("th", { scope: "col", text: h }); }))]),
        el("tbody", null, rows.length ? rows : [el("tr", null, [el("td", { text: "none", colspan: "5" })])])
      ]),
      scorerPlots.length ? el("h3", { text: "Scorers on this episode" }) : null,
      scorerPlots.length ? el("div", { "class": "scorers" }, scorerPlots) : null
    ]);
    detail.appendChild(panel);
    detail.hidden = false;
    document.getElementById("detail-h").focus();
  }
  detail.addEventListener("click", function (ev) { if (ev.target === detail) closeDetail(); });
  document.addEventListener("keydown", function (ev) { if (ev.key === "Escape" && !detail.hidden) closeDetail(); });
  function fromHash() {
    var m = /^#episode=(\d+)$/.exec(location.hash);
    if (m && byIndex[m[1]]) openDetail(Number(m[1]));
  }
  window.addEventListener("hashchange", fromHash);

  // ---- worst episodes per scorer ----
  function renderWorst() {
    var box = document.getElementById("worst");
    if (!box) return;
    var s = R.scorers.filter(function (x) { return x.folder === worstState.scorer; })[0];
    box.textContent = "";
    if (!s) return;
    var pages = Math.max(1, Math.ceil(s.worst.length / R.page_size));
    var rows = s.worst.slice(worstState.page * R.page_size, (worstState.page + 1) * R.page_size).map(function (i, k) {
      var e = byIndex[i], sc = e.scores[s.folder];
      return el("tr", { "data-mode": e.mode }, [
        el("td", { text: String(worstState.page * R.page_size + k + 1) }),
        el("td", { text: demo(e) }), el("td", { text: e.mode }), el("td", { text: e.source }),
        el("td", { text: sc[0] === null ? "\u2013" : sc[0].toFixed(3) }),
        el("td", null, [el("img", { src: "curves/" + s.folder + "/" + demo(e) + ".svg", loading: "lazy", alt: curveAlt(e, s.folder), width: 320, height: 110 })]),
        el("td", null, [el("button", { type: "button", on: { click: function (ev) { lastOpener = ev.currentTarget; openDetail(i); } } }, ["Details"])])
      ]);
    });
    box.appendChild(el("table", { "class": "worst" }, [
      el("caption", { text: s.folder + ": episodes by mean absolute error, worst first" }),
      el("thead", null, [el("tr", null, ["rank", "episode", "mode", "source", "MAE", "predicted vs label", ""].map(function (h) { return el("th", { scope: "col", text: h }); }))]),
      el("tbody", null, rows)
    ]));
    pager(document.getElementById("worst-pager"), worstState.page, pages, function (p) { worstState.page = p; renderWorst(); });
  }
  var ws = document.getElementById("worst-scorer");
  if (ws) {
    R.scorers.forEach(function (s) { ws.appendChild(el("option", { value: s.folder, text: s.folder })); });
    ws.addEventListener("change", function () { worstState.scorer = ws.value; worstState.page = 0; renderWorst(); });
  }

  renderGallery();
  renderWorst();
  fromHash();
})();
