// MonitorPage.h: the monitor's page.
#include "MonitorPage.h"

namespace segue::cli {

const char* const kMonitorPage = R"html(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>segue monitor</title>
<style>
  body { background: #101016; color: #dcdce6; font: 13px "DejaVu Sans", sans-serif; margin: 16px; }
  h1 { font-size: 16px; margin: 0 0 4px 0; }
  h2 { font-size: 13px; color: #9696a5; margin: 14px 0 6px 0; font-weight: normal; }
  .row { display: flex; gap: 28px; align-items: flex-start; }
  .meter { display: flex; align-items: center; gap: 8px; margin: 2px 0; }
  .meter .name { width: 110px; text-align: right; color: #b4b4c4; }
  .meter .track { width: 320px; height: 10px; background: #2c2c38; position: relative; }
  .meter .rms { position: absolute; left: 0; top: 0; height: 10px; background: #3c8c6e; }
  .meter .peak { position: absolute; top: 0; width: 2px; height: 10px; background: #f0e060; }
  .meter .value { width: 90px; font-variant-numeric: tabular-nums; color: #9696a5; }
  .big { font-size: 20px; }
  #events { list-style: none; padding: 0; margin: 0; max-height: 220px; overflow: hidden; color: #9696a5; }
  #events li.cue_start, #events li.transition_performed { color: #7cd07c; }
  #events li.stinger_played { color: #f0e060; }
  #events li.stinger_rejected, #faults li { color: #ff5050; }
  canvas { background: #16161e; }
  td { padding: 0 10px 0 0; }
</style>
</head>
<body>
<h1>segue monitor <span id="scene"></span></h1>
<div id="clock">waiting for the engine...</div>
<div class="row">
  <div>
    <h2>music</h2>
    <table>
      <tr><td>category</td><td class="big" id="category">-</td></tr>
      <tr><td>cue</td><td class="big" id="cue">-</td></tr>
      <tr><td>bar:beat</td><td class="big" id="barbeat">-</td></tr>
      <tr><td>intensity</td><td id="intensity">-</td></tr>
    </table>
    <h2>voices</h2>
    <table>
      <tr><td>real</td><td id="voices-real">0</td><td>virtual</td><td id="voices-virtual">0</td></tr>
      <tr><td>peak</td><td id="voices-peak">0</td><td>started</td><td id="voices-started">0</td></tr>
      <tr><td>stolen</td><td id="voices-stolen">0</td><td>underruns</td><td id="underruns">0</td></tr>
    </table>
  </div>
  <div>
    <h2>bus meters (peak, rms; -60 .. 0 dBFS)</h2>
    <div id="meters"></div>
  </div>
</div>
<h2>music events, last 20 s (now at the right)</h2>
<canvas id="timeline" width="1000" height="110"></canvas>
<div class="row">
  <div><h2>recent events</h2><ul id="events"></ul></div>
  <div><h2>plug-in faults</h2><ul id="faults"><li id="no-faults" style="color:#9696a5">none</li></ul></div>
</div>
<p style="color:#5a5a6a">state documents received: <span id="polls">0</span></p>
<script>
"use strict";
const kWindowSeconds = 20;
const maxPeak = {};
let polls = 0;
function text(id, value) { document.getElementById(id).textContent = value; }
function db(x) { return x > 0 ? Math.max(-120, 20 * Math.log10(x)) : -120; }
function width(x) { return Math.max(0, Math.min(100, (db(x) + 60) / 60 * 100)); }
function meters(buses) {
  const box = document.getElementById("meters");
  for (const b of buses) {
    let m = box.querySelector('.meter[data-bus="' + CSS.escape(b.name) + '"]');
    if (!m) {
      m = document.createElement("div");
      m.className = "meter";
      m.dataset.bus = b.name;
      m.innerHTML = '<span class="name"></span><span class="track"><span class="rms"></span>' +
                    '<span class="peak"></span></span><span class="value"></span>';
      m.querySelector(".name").textContent = b.name;
      box.appendChild(m);
    }
    maxPeak[b.name] = Math.max(maxPeak[b.name] || 0, b.peak);
    m.dataset.peak = b.peak.toFixed(6);
    m.dataset.maxPeak = maxPeak[b.name].toFixed(6);
    m.querySelector(".rms").style.width = width(b.rms) + "%";
    m.querySelector(".peak").style.left = width(b.peak) + "%";
    m.querySelector(".value").textContent = b.peak_dbfs.toFixed(1) + " dBFS";
  }
}
const colours = { bar: "#44445a", beat: "#2c2c38", cue_start: "#7cd07c", cue_end: "#4a7a4a",
                  transition_scheduled: "#78aae6", transition_performed: "#78aae6",
                  stinger_played: "#f0e060", stinger_scheduled: "#a09040", stinger_rejected: "#ff5050",
                  category_changed: "#e0a040", marker: "#c080f0", stopped: "#ffffff" };
function timeline(state) {
  const c = document.getElementById("timeline"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const now = state.time_s, x = t => c.width - (now - t) / kWindowSeconds * c.width;
  g.font = "11px sans-serif";
  let labelRow = 0;
  for (const e of state.events) {
    if (e.time_s < now - kWindowSeconds) continue;
    const px = Math.round(x(e.time_s));
    g.fillStyle = colours[e.type] || "#888";
    const tall = e.type !== "beat" && e.type !== "bar";
    g.fillRect(px, tall ? 20 : 90, e.type === "beat" ? 1 : 2, tall ? 70 : 20);
    if (e.type === "bar") { g.fillStyle = "#77778a"; g.fillText(e.text.split(":")[0], px + 2, 106); }
    if (tall) { g.fillText(e.text, px + 3, 32 + 14 * (labelRow++ % 4)); }
  }
}
function events(list) {
  const ul = document.getElementById("events");
  ul.textContent = "";
  for (const e of list.filter(e => e.type !== "beat" && e.type !== "bar").slice(-14).reverse()) {
    const li = document.createElement("li");
    li.className = e.type;
    li.textContent = e.time_s.toFixed(2) + " s  " + e.type + "  " + e.text;
    ul.appendChild(li);
  }
}
function faults(list) {
  const ul = document.getElementById("faults");
  if (!list.length) return;
  ul.textContent = "";
  for (const f of list) {
    const li = document.createElement("li");
    li.textContent = f.time_s.toFixed(2) + " s  bus " + f.bus + ", insert " + f.insert + " bypassed";
    ul.appendChild(li);
  }
}
function show(state) {
  polls += 1;
  text("polls", polls);
  text("scene", state.scene);
  text("clock", state.time_s.toFixed(2) + " s (frame " + state.frame + " at " + state.sample_rate + " Hz)");
  if (state.music) {
    text("category", state.music.category || "-");
    text("cue", state.music.cue || "-");
    text("barbeat", state.music.bar > 0 ? state.music.bar + ":" + state.music.beat : "-");
    text("intensity", state.music.intensity.toFixed(2));
  }
  for (const k of ["real", "virtual", "peak", "started", "stolen"]) text("voices-" + k, state.voices[k]);
  text("underruns", state.underruns);
  meters(state.buses);
  timeline(state);
  events(state.events);
  faults(state.faults);
}
async function poll() {
  try {
    const response = await fetch("/state.json", { cache: "no-store" });
    if (response.ok) show(await response.json());
  } catch (e) {
    text("clock", "the monitor stopped (" + e + ")");
  }
  setTimeout(poll, 200);
}
poll();
</script>
</body>
</html>
)html";

} // namespace segue::cli
