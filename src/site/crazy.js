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
    if (KEYS.has(k)) {
      held.add(k);
      tapped.add(k);
      e.preventDefault();
    } else if (k === "m" && !e.repeat) {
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
    check(w.crazy_start(), "the world");
    engines = text().split("\n");
    message(show(location.hash));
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
