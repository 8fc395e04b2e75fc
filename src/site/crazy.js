// crazy.js: the page's glue to crazy.wasm, written by crazy-tools site.
// The module (crazy-tools' web/ crate) does the work: it reads the world's
// C64 files, runs Crazy's main loop and draws each frame as the blaster
// writes it; this script fetches, forwards keys and puts pixels on the
// canvas. Fragment syntax: docs/site.md.
"use strict";
(() => {
  const FPS = 25; // the main loop's rate, as `walk`'s default
  const MAX_TICKS = 5; // ticks one animation frame may catch up
  const $ = (id) => document.getElementById(id);
  const canvas = $("screen");
  const ctx = canvas.getContext("2d");
  const encoder = new TextEncoder();
  const decoder = new TextDecoder();
  let w = null; // the module's exports
  let still = false; // the clock stands
  let paused = false; // P (or the test hook) stopped it
  let dirty = true;
  let ticks = 0; // ticks run since `since`
  let since = 0;
  let engines = [];
  const token = new URLSearchParams(location.search).get("token");
  const editing = token !== null; // crazy-tools edit served the page
  const held = new Set(); // keys down
  const tapped = new Set(); // keys pressed since the last tick

  const memory = () => new Uint8Array(w.memory.buffer);
  const text = () => {
    const p = w.crazy_text();
    return decoder.decode(memory().slice(p, p + w.crazy_text_len()));
  };
  const put = (bytes) => {
    const p = w.crazy_buffer(bytes.length);
    if (p === 0) throw new Error(`${bytes.length} bytes is more than the module takes`);
    memory().set(bytes, p);
  };
  const check = (r, what) => {
    if (r !== 0) throw new Error(`${what}: ${text()}`);
  };
  const message = (m) => {
    $("message").textContent = m;
  };

  async function fetchBytes(url) {
    const r = await fetch(url);
    if (!r.ok) throw new Error(`${url}: ${r.status} ${r.statusText}`);
    return new Uint8Array(await r.arrayBuffer());
  }

  // Applies a fragment (the part after '#'); returns the message, "" when
  // it was shown. A fragment that does not parse changes nothing.
  function show(hash) {
    let f;
    try {
      f = decodeURIComponent(hash.replace(/^#/, ""));
    } catch (e) {
      return `the fragment's % escapes do not decode: ${hash}`;
    }
    if (editing && !f.split("&").includes("map")) f = f ? `${f}&map` : "map";
    put(encoder.encode(f));
    if (w.crazy_fragment() !== 0) return `#${f}: ${text()}`;
    still = w.crazy_still() === 1;
    document.body.classList.toggle("bare", w.crazy_bare() === 1);
    resetClock();
    dirty = true;
    return "";
  }

  function resetClock() {
    ticks = 0;
    since = performance.now();
  }

  function joystick() {
    const on = (...keys) => keys.some((k) => held.has(k) || tapped.has(k));
    const move = (on("ArrowUp", "w") ? 1 : 0) - (on("ArrowDown", "s") ? 1 : 0);
    const turn = (on("ArrowLeft", "a") ? 1 : 0) - (on("ArrowRight", "d") ? 1 : 0);
    tapped.clear();
    return [move, turn];
  }

  function draw() {
    paint(w.crazy_render());
  }

  // Puts the module's pixels at `p` on the canvas and updates the status.
  function paint(p) {
    const width = w.crazy_width();
    const height = w.crazy_height();
    if (canvas.width !== width || canvas.height !== height) {
      canvas.width = width;
      canvas.height = height;
    }
    const pixels = new Uint8ClampedArray(w.memory.buffer, p, width * height * 4);
    ctx.putImageData(new ImageData(pixels, width, height), 0, 0);
    const { x, y, theta, frame, engine, short, reach } = status();
    $("status").textContent =
      `x ${(x / 256).toFixed(3)}, y ${(y / 256).toFixed(3)}, theta ${theta} of 64 · frame ${frame} · engine ${engine}` +
      (short > 0
        ? ` · ${short} of 160 columns ran out of steps (the seed's cap, 16` +
          (reach > 0 ? `; ${reach} reaches the far walls)` : ")")
        : "") +
      (still || paused ? " · clock stopped" : "");
    check(w.crazy_link(), "link");
    $("link").href = `#${text()}`;
    dirty = false;
  }

  // The pose (8.8 raw), the frame and the engine.
  function status() {
    check(w.crazy_status(), "status");
    const [x, y, theta, frame, engine, short, reach] = text().split(" ");
    return { x: +x, y: +y, theta: +theta, frame: +frame, engine, short: +short, reach: +reach };
  }

  function loop(now) {
    if (!still && !paused) {
      const due = Math.floor(((now - since) * FPS) / 1000);
      let n = Math.min(due - ticks, MAX_TICKS);
      if (due - ticks > MAX_TICKS) ticks = due - MAX_TICKS; // fell behind: drop
      for (; n > 0; n--) {
        const [move, turn] = joystick();
        w.crazy_tick(move, turn);
        ticks++;
        dirty = true;
      }
    }
    if (dirty) draw();
    requestAnimationFrame(loop);
  }

  const KEYS = new Set(["ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight", "w", "a", "s", "d"]);
  function keydown(e) {
    const k = e.key.length === 1 ? e.key.toLowerCase() : e.key;
    if (editing && (e.ctrlKey || e.metaKey) && (k === "z" || k === "y")) {
      if (k === "y" || e.shiftKey) redo();
      else undo();
      e.preventDefault();
      return;
    }
    if (KEYS.has(k)) {
      held.add(k);
      tapped.add(k);
      e.preventDefault();
    } else if (k === "m" && !e.repeat && !editing) {
      w.crazy_toggle_map();
      dirty = true;
    } else if (k === "e" && !e.repeat) {
      w.crazy_set_engine(engines.indexOf(status().engine) + 1);
      dirty = true;
    } else if (k === "p" && !e.repeat) {
      paused = !paused;
      resetClock();
      dirty = true;
    }
  }

  // serve --watch answers /_watch with the build's number: a new one
  // reloads the page. Any other server answers 404 and the page stops
  // asking.
  async function watch() {
    let first = null;
    for (;;) {
      let r;
      try {
        r = await fetch("_watch", { cache: "no-store" });
      } catch (e) {
        await new Promise((ok) => setTimeout(ok, 1000));
        continue;
      }
      if (!r.ok) return;
      const build = await r.text();
      if (first === null) first = build;
      else if (build !== first) location.reload();
      await new Promise((ok) => setTimeout(ok, 500));
    }
  }


  // ---- The editor (crazy-tools edit): the text map painted from the map
  // from above, compiled by the module with the symbol table (as mapmake
  // compiles it) after every change, and saved to the project.
  const ed = {
    map: "", // the text map as painted
    mapVersion: "", // the version of the file the page loaded
    symbols: [], // {ch, value, x, y}
    brush: null, // the symbol painted (a character; " " is floor)
    undo: [],
    redo: [],
    drag: null, // "paint" or "pose" while a button is held
    gap: "", // the border's first gap, "X Y", or ""
    symText: "", // the symbol table as the page has it (dropped textures in)
    symSaved: "", // ... and as it was loaded or last saved
    symVersion: "",
    listText: "", // the texture list likewise
    listSaved: "",
    listVersion: "",
    defaultOptions: "", // the list's default line's options
    pictures: [], // dropped: {n, file, bytes, ext, options, name, listed}
    dither: null, // the dither module's exports, once loaded
    ditherOf: null, // the picture's bytes the dither module holds
    saving: false, // a save is on its way
    dropping: Promise.resolve(null), // the last drop, for tests
    drops: 0, // drops seen
  };
  const MAX_PICTURE = 16 * 1024 * 1024; // what the server takes (site::edit::MAX_PICTURE)

  async function editFetch(path, options = {}) {
    const headers = Object.assign({ "X-Crazy-Token": token }, options.headers || {});
    return fetch(`_edit/${path}`, Object.assign({}, options, { headers, cache: "no-store" }));
  }

  async function editText(path) {
    const r = await editFetch(path);
    const t = await r.text();
    if (!r.ok) throw new Error(`${path}: ${r.status} ${t}`);
    return { text: t, version: r.headers.get("X-Crazy-Version") };
  }

  // Compiles `text` in the module and shows it; false (and the reason on
  // the page) when the module refuses it.
  function compile(t) {
    put(encoder.encode(t));
    if (w.crazy_edit_map() !== 0) {
      message(text());
      return false;
    }
    ed.gap = text();
    ed.map = t;
    dirty = true;
    return true;
  }

  function saidBorder() {
    return ed.gap
      ? `the border is open at ${ed.gap} (squares from the left, from the bottom line): saving needs --allow-open-border`
      : "";
  }

  // Squares of the map from above under a mouse event, or null.
  function mapPoint(e) {
    const r = canvas.getBoundingClientRect();
    const px = Math.floor(((e.clientX - r.left) * canvas.width) / r.width);
    const py = Math.floor(((e.clientY - r.top) * canvas.height) / r.height);
    if (px < 0 || py < 0 || w.crazy_map_point(px, py) !== 0) return null;
    const [x, y] = text().split(" ").map(Number);
    return { x, y };
  }

  function mapLines() {
    return ed.map.split("\n");
  }

  // The character at square (x, y) (y up from the bottom line) and its
  // place in the text.
  function square(p) {
    const lines = mapLines();
    const h = lines.length - (lines[lines.length - 1] === "" ? 1 : 0);
    const line = h - 1 - Math.floor(p.y);
    const col = Math.floor(p.x);
    return { lines, line, col, ch: (lines[line] || "")[col] };
  }

  function paintAt(p) {
    const s = square(p);
    if (ed.brush === null || s.ch === undefined || s.ch === ed.brush) return;
    const l = s.lines[s.line];
    s.lines[s.line] = l.slice(0, s.col) + ed.brush + l.slice(s.col + 1);
    if (compile(s.lines.join("\n"))) message(saidBorder());
  }

  // What undo and redo step between: the text map, the symbol table and
  // which dropped pictures are in (a drop changes the table, or fills a
  // number the table names already; one undone leaves the module and is
  // not saved).
  const state = () => ({ map: ed.map, sym: ed.symText, active: ed.pictures.map((p) => p.active) });
  const sameState = (a, b) =>
    a.map === b.map && a.sym === b.sym && a.active.length === b.active.length && a.active.every((x, i) => x === b.active[i]);

  // The dropped pictures in or out of the module as `active` says (those
  // past its end are out).
  function setActive(active) {
    ed.pictures.forEach((p, i) => {
      const want = active[i] === true;
      if (want === p.active) return;
      if (want) {
        put(p.bitmap);
        check(w.crazy_add_texture(p.n), p.file);
      } else {
        check(w.crazy_remove_texture(p.n), p.file);
      }
      p.active = want;
    });
  }

  function startStroke() {
    ed.undo.push(state());
    ed.redo = [];
  }

  // The page put back to `st`: the table (when it differs) and the map,
  // compiled; false, and nothing changed, when the module refuses it.
  function restore(st) {
    const was = state();
    if (st.sym !== was.sym) setSymbols(st.sym);
    setActive(st.active);
    if (compile(st.map)) {
      if (st.sym !== was.sym || !sameState({ ...was, map: "" }, { ...st, map: "" })) {
        palette();
        choose(ed.brush);
      }
      return true;
    }
    if (st.sym !== was.sym) setSymbols(was.sym);
    setActive(was.active);
    return false;
  }

  function undo() {
    if (!ed.undo.length) return;
    const was = state();
    if (restore(ed.undo[ed.undo.length - 1])) {
      ed.undo.pop();
      ed.redo.push(was);
      message(saidBorder());
    }
  }

  function redo() {
    if (!ed.redo.length) return;
    const was = state();
    if (restore(ed.redo[ed.redo.length - 1])) {
      ed.redo.pop();
      ed.undo.push(was);
      message(saidBorder());
    }
  }

  function choose(ch) {
    ed.brush = ch;
    for (const b of document.querySelectorAll("#palette button")) {
      b.classList.toggle("chosen", b.dataset.ch === ch);
    }
  }

  function nearPlayer(p) {
    const { x, y } = status();
    return Math.hypot(p.x - x / 256, p.y - y / 256) < 0.75;
  }

  function mousedown(e) {
    const p = mapPoint(e);
    if (!p) return;
    e.preventDefault();
    if (e.button === 2) {
      const s = square(p);
      if (s.ch !== undefined) choose(s.ch);
      return;
    }
    if (e.button !== 0) return;
    if (nearPlayer(p)) {
      ed.drag = "pose";
      return;
    }
    ed.drag = "paint";
    startStroke();
    const before = ed.map;
    paintAt(p);
    // A click that changed nothing is no step to undo.
    if (ed.map === before) ed.undo.pop();
    else ed.stroke = true;
  }

  function mousemove(e) {
    if (!ed.drag) return;
    const p = mapPoint(e);
    if (!p) return;
    if (ed.drag === "pose") {
      if (w.crazy_place(Math.round(p.x * 256), Math.round(p.y * 256)) === 0) dirty = true;
      return;
    }
    if (!ed.stroke) {
      startStroke();
      ed.stroke = true;
    }
    paintAt(p);
  }

  function mouseup() {
    if (ed.drag === "paint" && ed.stroke && sameState(ed.undo[ed.undo.length - 1], state())) ed.undo.pop();
    ed.drag = null;
    ed.stroke = false;
  }

  // PUTs the files that changed, together, each over the version the page
  // loaded (site::edit::save_parts): the server writes all of them or none.
  // The status, and each file's version now ({list, symbols, map}), or
  // null with the server's answer on the page.
  async function putSave(parts) {
    const body = parts.map((p) => `${p.name} ${p.base} ${encoder.encode(p.text).length}\n${p.text}`).join("");
    const r = await editFetch("save", {
      method: "PUT",
      headers: { "Content-Type": "text/plain; charset=utf-8" },
      body,
    });
    const said = await r.text();
    if (r.ok) {
      const versions = {};
      for (const kv of (r.headers.get("X-Crazy-Versions") || "").split(" ")) {
        const [k, v] = kv.split("=");
        versions[k] = v;
      }
      return { status: r.status, versions };
    }
    message(said);
    $("reload").hidden = r.status !== 409;
    return { status: r.status, versions: null };
  }

  // A dropped picture written beside the list under a free name (never over
  // a file: the server answers 409 for a name taken, and the next is
  // tried): the status, and the name on p.
  async function upload(p) {
    for (let k = 1; k <= 100; k++) {
      put(encoder.encode(`${p.ext} ${p.file}`));
      check(w.crazy_picture_name(k), "the picture's name");
      const name = text();
      const r = await editFetch(`picture/${encodeURIComponent(name)}`, { method: "PUT", body: p.bytes });
      const said = await r.text();
      if (r.status === 201) {
        p.name = name;
        return 201;
      }
      if (r.status !== 409) {
        message(`${p.file}: ${said}`);
        return r.status;
      }
    }
    message(`${p.file}: no free name beside the list (tried 100)`);
    return 409;
  }

  const used = (n) => ed.symbols.some((s) => s.x === n || s.y === n);

  // Saves the dropped pictures still used (each a new file beside the
  // list, and one line of the list), then the list, the symbol table and
  // the map together, all or none: the last status.
  async function save() {
    if (ed.saving) {
      message("a save is running: wait for it");
      return 429;
    }
    ed.saving = true;
    try {
      return await saveAll();
    } finally {
      ed.saving = false;
    }
  }

  async function saveAll() {
    for (const p of ed.pictures) {
      if (p.listed || !p.active || !used(p.n)) continue;
      if (!p.name) {
        const st = await upload(p);
        if (st !== 201) return st;
      }
      put(encoder.encode(p.options ? `${p.name} ${p.options}` : p.name));
      if (w.crazy_add_line(p.n) !== 0) {
        message(text());
        return 422;
      }
      ed.listText = text();
      p.listed = true;
    }
    // What is sent; the page may change while the answer comes.
    const parts = [];
    if (ed.listText !== ed.listSaved) parts.push({ name: "list", base: ed.listVersion, text: ed.listText });
    if (ed.symText !== ed.symSaved) parts.push({ name: "symbols", base: ed.symVersion, text: ed.symText });
    parts.push({ name: "map", base: ed.mapVersion, text: ed.map });
    const r = await putSave(parts);
    if (!r.versions) return r.status;
    // Only the files sent take their new versions: one not sent keeps the
    // version the page read, so a change on disk to it is still refused.
    for (const p of parts) {
      if (p.name === "list") [ed.listVersion, ed.listSaved] = [r.versions.list, p.text];
      if (p.name === "symbols") [ed.symVersion, ed.symSaved] = [r.versions.symbols, p.text];
      if (p.name === "map") ed.mapVersion = r.versions.map;
    }
    message("saved");
    return r.status;
  }

  // The editor's dither module (web-dither/), loaded at the first drop.
  async function ditherModule() {
    if (!ed.dither) {
      const { instance } = await WebAssembly.instantiate(await fetchBytes("dither.wasm"), {});
      const d = instance.exports;
      if (d.crazy_dither_abi() !== 1) throw new Error("dither.wasm is not the module this page was written for");
      ed.dither = d;
    }
    return ed.dither;
  }

  const pens = () => [0, 1, 2, 3].map((i) => w.crazy_pen(i));
  const ditherText = (d) => {
    const m = new Uint8Array(d.memory.buffer);
    return decoder.decode(m.slice(d.crazy_dither_text(), d.crazy_dither_text() + d.crazy_dither_text_len()));
  };
  const ditherOut = (d) =>
    new Uint8Array(d.memory.buffer).slice(d.crazy_dither_bytes(), d.crazy_dither_bytes() + d.crazy_dither_bytes_len());

  // Dithers a picture file's `bytes` (named `name`) in the page: the
  // .bitmap file's bytes, the extension of its format, its blurred ΔE00 and
  // the milliseconds the module took. The module keeps the picture for
  // `ditherAgain`.
  async function ditherBytes(name, bytes, options) {
    const d = await ditherModule();
    const o = encoder.encode(options);
    const p = d.crazy_dither_buffer(o.length + bytes.length);
    if (p === 0) throw new Error(`${name}: ${bytes.length} bytes is more than the editor takes (16 MiB)`);
    const mem = new Uint8Array(d.memory.buffer);
    mem.set(o, p);
    mem.set(bytes, p + o.length);
    const t0 = performance.now();
    const r = d.crazy_dither(o.length, ...pens());
    const ms = performance.now() - t0;
    const said = ditherText(d);
    ed.ditherOf = r === 0 ? bytes : null;
    if (r !== 0) throw new Error(`${name}: ${said.replace(/^the picture: /, "")}`);
    return { bitmap: ditherOut(d), ext: said, error: d.crazy_dither_error(), ms };
  }

  // The picture the module holds, dithered with other options.
  function ditherAgain(options) {
    const d = ed.dither;
    const o = encoder.encode(options);
    const p = d.crazy_dither_buffer(o.length);
    new Uint8Array(d.memory.buffer).set(o, p);
    const t0 = performance.now();
    if (d.crazy_dither_again(o.length) !== 0) throw new Error(`${options}: ${ditherText(d)}`);
    return { bitmap: ditherOut(d), error: d.crazy_dither_error(), ms: performance.now() - t0 };
  }

  async function ditherFile(file, options) {
    const bytes = new Uint8Array(await file.arrayBuffer());
    const d = await ditherBytes(file.name, bytes, options);
    d.bytes = bytes;
    return d;
  }

  // A picture dropped for the symbols of map value `value`, on `side`
  // ("x", "y" or "both"): dithered with the options chosen (or the list's
  // default), a new texture number, the symbols textured with it, the
  // frame drawn with it. Refused with one message, nothing changed.
  async function dropPicture(file, value, side) {
    const chosen = $("options").value.trim();
    const options = chosen || ed.defaultOptions;
    if (file.size > MAX_PICTURE) {
      message(`${file.name}: ${file.size} bytes is more than the editor takes (16 MiB): nothing changed`);
      return null;
    }
    const syms = ed.symbols.filter((s) => s.value === value);
    if (!syms.length) {
      message(`no symbol has map value ${value}`);
      return null;
    }
    message(`dithering ${file.name} (${options || "dither's defaults"})…`);
    // Two frames, so the message is on the screen before the module runs.
    await new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok)));
    let d;
    try {
      d = await ditherFile(file, options);
    } catch (e) {
      message(`${e.message}: nothing changed`);
      return null;
    }
    // A side whose number no picture gives yet (a new world's table names
    // its walls' numbers before any picture) gets the picture under that
    // number, the table as it was; else a number nothing has or names.
    const was = side === "both" ? 0 : syms[0][side];
    const n = was && w.crazy_texture(was) === 0 ? was : w.crazy_free_texture();
    if (n === 0) {
      message(`${file.name}: every texture number 1..236 is taken: nothing changed`);
      return null;
    }
    const x = side === "y" ? syms[0].x : n;
    const y = side === "x" ? syms[0].y : n;
    put(d.bitmap);
    check(w.crazy_add_texture(n), file.name);
    const before = state();
    if (w.crazy_retexture(value, x, y) !== 0) {
      message(text());
      return null;
    }
    ed.undo.push(before);
    ed.redo = [];
    ed.symText = text();
    for (const s of syms) {
      s.x = x;
      s.y = y;
    }
    ed.pictures.push({
      n,
      file: file.name,
      bytes: d.bytes,
      bitmap: d.bitmap,
      ext: d.ext,
      options: chosen,
      name: null,
      listed: false,
      active: true,
    });
    $("compare").disabled = false;
    $("methods").hidden = true;
    compile(ed.map);
    palette();
    choose(ed.brush);
    const names = syms.map((s) => `'${s.ch}'`).join(", ");
    message(
      `${file.name}: texture ${n} on ${names} (${side === "both" ? "both sides" : `${side} side`}), ` +
        `dithered in ${Math.round(d.ms)} ms; save to keep it`,
    );
    return { n, ms: d.ms };
  }

  // ---- The methods panel: the last picture dropped by each method of
  // site::edit::PANEL, at the wall heights the player sees (the blaster's
  // rows and columns of a face-on wall, far::far_rows and far_cols), each
  // with its blurred ΔE00; a click makes that one the texture.
  const HEIGHTS = [160, 112, 80, 56, 40]; // the full wall and far::FAR_HEIGHTS

  // RGBA pixels (80x160) drawn as a face-on wall of each height.
  function walls(rgba) {
    const box = document.createElement("span");
    box.className = "walls";
    for (const h of HEIGHTS) {
      check(w.crazy_far(h), "far");
      const [rows, cols] = text()
        .split(";")
        .map((t) => t.split(" ").map(Number));
      const c = document.createElement("canvas");
      c.width = 2 * cols.length;
      c.height = h;
      c.title = `a wall ${h} rows high`;
      const g = c.getContext("2d");
      const img = g.createImageData(c.width, h);
      rows.forEach((r, y) =>
        cols.forEach((t, x) => {
          const from = rgba.subarray((r * 80 + t) * 4, (r * 80 + t) * 4 + 4);
          img.data.set(from, (y * c.width + 2 * x) * 4);
          img.data.set(from, (y * c.width + 2 * x + 1) * 4);
        }),
      );
      g.putImageData(img, 0, 0);
      box.append(c);
    }
    return box;
  }

  function bitmapRgba(bitmap) {
    put(bitmap);
    const p = w.crazy_bitmap_rgba();
    if (p === 0) throw new Error(text());
    return new Uint8Array(w.memory.buffer, p, w.crazy_bytes_len()).slice();
  }

  const same = (a, b) => a.split(/\s+/).filter(Boolean).join(" ") === b.split(/\s+/).filter(Boolean).join(" ");

  // Shows the panel for the last picture dropped: [{options, error}].
  async function compare() {
    const p = ed.pictures[ed.pictures.length - 1];
    if (!p) {
      message("drop a picture first");
      return null;
    }
    const d = await ditherModule();
    d.crazy_dither_panel();
    const methods = ditherText(d).split("\n");
    message(`dithering ${p.file} by ${methods.length} methods…`);
    await new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok)));
    const used = p.options || ed.defaultOptions;
    if (ed.ditherOf !== p.bytes) await ditherBytes(p.file, p.bytes, used);
    const box = $("methods");
    box.replaceChildren();
    const head = document.createElement("p");
    const src = new Uint8Array(d.memory.buffer, d.crazy_dither_source(), 80 * 160 * 4).slice();
    head.append(`${p.file}, texture ${p.n}, as the dither reads it: `, walls(src));
    box.append(head);
    const out = [];
    const t0 = performance.now();
    for (const o of methods) {
      const r = ditherAgain(o);
      out.push({ options: o, error: r.error, ms: r.ms });
      const b = document.createElement("button");
      b.dataset.options = o;
      b.classList.toggle("chosen", same(o, used));
      const label = document.createElement("span");
      label.textContent = `${o}: blurred ΔE00 ${r.error.toFixed(2)}`;
      b.append(label, walls(bitmapRgba(r.bitmap)));
      b.addEventListener("click", () => pick(p, o, r.bitmap));
      box.append(b);
    }
    box.hidden = false;
    message(`${p.file} by ${methods.length} methods in ${Math.round(performance.now() - t0)} ms: click one to use it`);
    return out;
  }

  // The panel's method `o` is picture p's texture from now on.
  function pick(p, o, bitmap) {
    if (p.listed) {
      message(`${p.file} is saved already: drop it again to dither it otherwise`);
      return;
    }
    if (!p.active) {
      message(`${p.file}'s drop is undone: redo it first`);
      return;
    }
    put(bitmap);
    check(w.crazy_add_texture(p.n), p.file);
    p.bitmap = bitmap;
    p.options = same(o, ed.defaultOptions) ? "" : o;
    for (const b of document.querySelectorAll("#methods button")) b.classList.toggle("chosen", b.dataset.options === o);
    compile(ed.map);
    palette();
    choose(ed.brush);
    message(`${p.file}: texture ${p.n} by ${o}; save to keep it`);
  }

  function dropFiles(e, value, side) {
    e.preventDefault();
    ed.drops++;
    const files = e.dataTransfer ? Array.from(e.dataTransfer.files) : [];
    if (files.length !== 1) {
      message("drop one picture file (PNG, JPEG, GIF, BMP or WebP)");
      ed.dropping = Promise.resolve(null);
      return;
    }
    ed.dropping = dropPicture(files[0], value, side);
  }

  // A drop on the frame: the wall under it (the column's ray's hit).
  function dropOnFrame(e) {
    const r = canvas.getBoundingClientRect();
    const px = Math.floor(((e.clientX - r.left) * canvas.width) / r.width);
    const py = Math.floor(((e.clientY - r.top) * canvas.height) / r.height);
    if (px < 0 || py < 0 || w.crazy_wall(px, py) !== 0) {
      e.preventDefault();
      ed.drops++;
      ed.dropping = Promise.resolve(null);
      message("drop a picture on a wall of the frame, or on a symbol of the palette");
      return;
    }
    const [, , side, , value] = text().split(" ");
    dropFiles(e, +value, side);
  }

  async function reload() {
    const m = await editText("map");
    await loadTables();
    palette();
    choose(ed.brush);
    ed.mapVersion = m.version;
    ed.undo = [];
    ed.redo = [];
    $("reload").hidden = true;
    if (compile(m.text)) message(saidBorder() || "reloaded from disk");
  }

  function textureCanvas(n) {
    const c = document.createElement("canvas");
    c.width = 80;
    c.height = 160;
    c.title = `texture ${n}`;
    const p = w.crazy_texture(n);
    if (p !== 0) {
      const px = new Uint8ClampedArray(w.memory.buffer, p, 80 * 160 * 4).slice();
      c.getContext("2d").putImageData(new ImageData(px, 80, 160), 0, 0);
    }
    return c;
  }

  function palette() {
    const box = $("palette");
    box.hidden = false;
    box.replaceChildren();
    const add = (ch, label, textures, value) => {
      const b = document.createElement("button");
      b.dataset.ch = ch;
      b.title = label;
      const name = document.createElement("span");
      name.textContent = ch === " " ? "floor" : ch;
      const canvases = textures.map(textureCanvas);
      canvases.forEach((c, i) => (c.dataset.side = i === 0 ? "x" : "y"));
      b.append(name, ...canvases);
      b.addEventListener("click", () => choose(ch));
      if (value !== undefined) {
        // A picture dropped on a texture gives that side a new one; on the
        // symbol's name, both sides.
        b.addEventListener("dragover", (e) => e.preventDefault());
        b.addEventListener("drop", (e) => dropFiles(e, value, e.target.dataset.side || "both"));
      }
      box.append(b);
    };
    add(" ", "empty: floor", []);
    for (const s of ed.symbols)
      add(s.ch, `'${s.ch}' value ${s.value}: x side texture ${s.x}, y side ${s.y} (drop a picture here)`, [s.x, s.y], s.value);
  }

  // The symbol table's text `t` into the module, and its symbols here.
  function setSymbols(t) {
    put(encoder.encode(t));
    check(w.crazy_symbols(), "the symbol table");
    ed.symText = t;
    ed.symbols = text()
      .split("\n")
      .filter((l) => l)
      .map((l) => {
        const [c, value, x, y] = l.split(" ").map(Number);
        return { ch: String.fromCharCode(c), value, x, y };
      });
  }

  // The symbol table and the texture list from the server, into the module.
  async function loadTables() {
    const sym = await editText("symbols");
    setSymbols(sym.text);
    ed.symSaved = sym.text;
    ed.symVersion = sym.version;
    const list = await editText("list");
    put(encoder.encode(list.text));
    check(w.crazy_list(), "the texture list");
    ed.defaultOptions = text();
    ed.listText = ed.listSaved = list.text;
    ed.listVersion = list.version;
    ed.pictures = [];
    $("options").placeholder = ed.defaultOptions || "dither's defaults";
  }

  async function startEditing() {
    await loadTables();
    const m = await editText("map");
    ed.mapVersion = m.version;
    put(encoder.encode(m.text));
    check(w.crazy_edit_map(), "the map");
    ed.gap = text();
    ed.map = m.text;
    palette();
    choose(ed.symbols.length ? ed.symbols[0].ch : " ");
    $("editor").hidden = false;
    $("save").addEventListener("click", save);
    $("undo").addEventListener("click", undo);
    $("redo").addEventListener("click", redo);
    $("reload").addEventListener("click", reload);
    $("compare").addEventListener("click", () => {
      ed.comparing = compare().catch((e) => message(e.message));
    });
    canvas.addEventListener("mousedown", mousedown);
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    canvas.addEventListener("dragover", (e) => e.preventDefault());
    canvas.addEventListener("drop", dropOnFrame);
    // A picture dropped anywhere else is not opened by the browser.
    window.addEventListener("dragover", (e) => e.preventDefault());
    window.addEventListener("drop", (e) => {
      if (!e.defaultPrevented) {
        e.preventDefault();
        ed.drops++;
        ed.dropping = Promise.resolve(null);
        message("drop a picture on a wall of the frame, or on a symbol of the palette");
      }
    });
    window.addEventListener("mousemove", mousemove);
    window.addEventListener("mouseup", mouseup);
    message(saidBorder());
    dirty = true;
  }

  async function start() {
    const wasm = await fetchBytes("crazy.wasm");
    const { instance } = await WebAssembly.instantiate(wasm, {});
    w = instance.exports;
    if (w.crazy_abi() !== 1) throw new Error("crazy.wasm is not the module this page was written for");
    put(await fetchBytes("world/world.txt"));
    check(w.crazy_world(), "world/world.txt");
    const names = text().split("\n");
    const files = await Promise.all(names.map((n) => fetchBytes(`world/${n}`)));
    files.forEach((bytes, i) => {
      put(bytes);
      check(w.crazy_file(i), `world/${names[i]}`);
    });
    if (editing) w.crazy_edit_mode();
    check(w.crazy_start(), "the world");
    engines = text().split("\n");
    message(show(location.hash));
    if (editing) await startEditing();
    draw();
    window.addEventListener("hashchange", () => message(show(location.hash)));
    window.addEventListener("keydown", keydown);
    window.addEventListener("keyup", (e) => held.delete(e.key.length === 1 ? e.key.toLowerCase() : e.key));
    window.addEventListener("blur", () => held.clear());
    requestAnimationFrame(loop);
    watch();
  }

  // Hooks for tests and for embedding pages.
  let readyOk, readyFail;
  const ready = new Promise((ok, fail) => {
    readyOk = ok;
    readyFail = fail;
  });
  window.crazy = {
    ready,
    show: (hash) => {
      const m = show(hash);
      message(m);
      if (!m) draw();
      return m;
    },
    pause: () => {
      paused = true;
      dirty = true;
    },
    resume: () => {
      paused = false;
      resetClock();
    },
    status,
    // The editor's state, for tests: the text map painted, the map's file
    // as the module has it, undo, redo, save (its status).
    edit: {
      text: () => ed.map,
      brush: () => ed.brush,
      choose,
      undo,
      redo,
      save,
      reload,
      mapFile: () => {
        const p = w.crazy_map_file();
        return Array.from(new Uint8Array(w.memory.buffer, p, w.crazy_bytes_len()));
      },
      // Texture n's .bitmap file as the page has it (null: none).
      textureFile: (n) => {
        const p = w.crazy_texture_file(n);
        return p === 0 ? null : Array.from(new Uint8Array(w.memory.buffer, p, w.crazy_bytes_len()));
      },
      // The last drop: {n, ms} once dithered, null when refused.
      dropped: () => ed.dropping,
      compare,
      pens: () => pens(),
      drops: () => ed.drops,
      symbols: () => ed.symbols.map((s) => ({ ...s })),
      list: () => ed.listText,
      // Paints `frames` times, once an animation frame, as a drag paints:
      // square (x, y) of the map from above set to the chosen symbol and
      // back to floor in turn, the map compiled and the frame and the map
      // drawn each time; then the map as it was. Frames a second, and the
      // mean milliseconds of one paint and its drawing.
      paintBench: (frames, hash, x, y) =>
        new Promise((ok) => {
          show(hash || "");
          const [brush, keep] = [ed.brush, ed.map];
          let n = 0;
          let busy = 0;
          const t0 = performance.now();
          const step = () => {
            const a = performance.now();
            ed.brush = n % 2 ? " " : brush;
            paintAt({ x: x + 0.5, y: y + 0.5 });
            draw();
            busy += performance.now() - a;
            if (++n < frames) requestAnimationFrame(step);
            else {
              const fps = (n * 1000) / (performance.now() - t0);
              ed.brush = brush;
              compile(keep);
              draw();
              ok({ fps, ms: busy / n });
            }
          };
          requestAnimationFrame(step);
        }),
    },
    keys: () => {
      check(w.crazy_keys(), "keys");
      return text();
    },
    link: () => {
      check(w.crazy_link(), "link");
      return text();
    },
    // Draws `frames` frames, turning a step each, one per animation frame:
    // frames a second as requestAnimationFrame paces them, the mean
    // milliseconds the module and the canvas take for one, and of those
    // the module's alone (cast, blaster, scaling, colours).
    bench: (frames, hash) =>
      new Promise((ok) => {
        show(hash || "");
        let n = 0;
        let busy = 0;
        let module = 0;
        const t0 = performance.now();
        const step = () => {
          const a = performance.now();
          w.crazy_tick(0, 1);
          const p = w.crazy_render();
          module += performance.now() - a;
          paint(p);
          busy += performance.now() - a;
          if (++n < frames) requestAnimationFrame(step);
          else ok({ fps: (n * 1000) / (performance.now() - t0), ms: busy / n, module_ms: module / n });
        };
        requestAnimationFrame(step);
      }),
  };

  start().then(
    () => readyOk(),
    (e) => {
      message(`${e.message}`);
      $("status").textContent = "the world did not load";
      readyFail(e);
    },
  );
})();
