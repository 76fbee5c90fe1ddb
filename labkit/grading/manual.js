(function () {
  "use strict";
  var form = document.getElementById("sheet");
  var key = "labkit-manual:" + form.getAttribute("data-key");
  var lab = form.getAttribute("data-lab");
  var sections = Array.prototype.slice.call(document.querySelectorAll("section.q"));
  var rows = Array.prototype.slice.call(document.querySelectorAll("tr.row"));
  var statusEl = document.getElementById("status");
  var store = null;
  try { store = window.localStorage; store.getItem(key); } catch (e) { store = null; }
  function pts(tr) { return tr.querySelector("input.points"); }
  function com(tr) { return tr.querySelector("textarea.comment"); }
  function rowKey(tr) { return tr.getAttribute("data-student") + "\u0000" + tr.getAttribute("data-gid"); }
  function text(el) { return el ? el.textContent : ""; }
  function safe(t) { t = String(t); return /^[=+\-@\t\r]/.test(t) ? "'" + t : t; }
  function field(t) { t = String(t); return /[",\n\r]/.test(t) ? '"' + t.replace(/"/g, '""') + '"' : t; }
  function line(cells) { return cells.map(field).join(","); }
  function counts() {
    var done = 0;
    rows.forEach(function (tr) {
      var filled = pts(tr).value.trim() !== "";
      tr.classList.toggle("done", filled);
      if (filled) { done += 1; }
    });
    document.getElementById("count").textContent = done + " of " + rows.length + " answers have points";
  }
  function save() {
    if (!store) { return; }
    var out = {};
    rows.forEach(function (tr) { out[rowKey(tr)] = [pts(tr).value, com(tr).value]; });
    try { store.setItem(key, JSON.stringify(out)); } catch (e) { /* full or refused: the CSV is the record */ }
  }
  function load() {
    if (!store) { return; }
    var saved = {};
    try { saved = JSON.parse(store.getItem(key) || "{}") || {}; } catch (e) { saved = {}; }
    rows.forEach(function (tr) {
      var v = saved[rowKey(tr)];
      if (v && v.length === 2) { pts(tr).value = v[0]; com(tr).value = v[1]; }
    });
  }
  function build() {
    var problems = [];
    var out = [line(["student", "grade_id", "max_points", "points", "comment", "answer", "question", "lab"])];
    sections.forEach(function (sec) {
      var gid = sec.getAttribute("data-gid"), max = sec.getAttribute("data-max");
      var title = sec.getAttribute("data-title");
      out.push(line(["", safe(gid), max, "", safe(text(sec.querySelector("pre.scheme"))),
                     safe(text(sec.querySelector("pre.model"))), safe(title), safe(lab)]));
      Array.prototype.slice.call(sec.querySelectorAll("tr.row")).forEach(function (tr) {
        var input = pts(tr), v = input.value.trim(), who = tr.getAttribute("data-student");
        var bad = (input.validity && input.validity.badInput) ? "is not a number" :
                  (v !== "" && !(Number(v) >= 0 && Number(v) <= Number(max))) ? "must be between 0 and " + max : "";
        tr.classList.toggle("bad", !!bad);
        if (bad) { problems.push(who + " (" + title + "): the points " + bad); }
        out.push(line([safe(who), safe(gid), max, v, safe(com(tr).value), safe(text(tr.querySelector("pre.answer"))),
                       safe(title), safe(lab)]));
      });
    });
    return {csv: out.join("\n") + "\n", problems: problems};
  }
  function download() {
    var got = build();
    if (got.problems.length) {
      statusEl.className = "err";
      statusEl.textContent = "Not saved: " + got.problems.join("; ");
      return;
    }
    var name = decodeURIComponent((location.pathname.split("/").pop() || "")).replace(/\.html?$/i, "");
    var a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([got.csv], {type: "text/csv;charset=utf-8"}));
    a.download = form.getAttribute("data-csv") || (name || "manual") + ".csv";
    document.body.appendChild(a);
    a.click();
    setTimeout(function () { URL.revokeObjectURL(a.href); a.remove(); }, 2000);
    statusEl.className = "";
    statusEl.textContent = "Saved " + a.download + ": merge it with labkit grade manual-merge " +
      (form.getAttribute("data-table") || "grades.json") + " " + a.download;
  }
  window.labkitSheetCSV = function () { return build().csv; };
  load();
  counts();
  form.addEventListener("input", function () { save(); counts(); });
  form.addEventListener("submit", function (ev) { ev.preventDefault(); });
  document.getElementById("download").addEventListener("click", download);
  document.getElementById("forget").addEventListener("click", function () {
    if (store) { try { store.removeItem(key); } catch (e) { /* nothing kept */ } }
    form.reset();
    counts();
    statusEl.className = "";
    statusEl.textContent = "The entries kept in this browser are cleared; the page shows the grades it was made with.";
  });
}());
