# The demo pipeline: assets/ and maps/ in, everything a C64 needs (and
# previews of it) out/. `make` builds the tool first; `make -j` works.
CARGO  ?= cargo
# The tool. Unset, it is built here; `make BIN=/path/to/crazy-tools`, or
# `make BIN=crazy-tools` for the one `cargo install` put on PATH, uses that
# one and builds nothing. TOOL is what the rules depend on: the binary
# built here, nothing otherwise.
ifeq ($(origin BIN),undefined)
BIN    := target/release/crazy-tools
TOOL   := $(BIN)
# Everything under src/, not only the .rs files: include_bytes! reads the
# report's font from there.
SRC    := $(shell find src -type f) Cargo.toml Cargo.lock
else
TOOL   :=
endif

# The page's engine (crazy-tools site) is in the binary: the web/ crate
# built for wasm32-unknown-unknown, committed as src/cli/crazy.wasm, so
# the site needs nothing else; the editor's dither (crazy-tools edit), the
# web-dither/ crate, likewise as src/cli/dither.wasm. `make
# WASM=/path/to/module.wasm` makes the page use another engine. Here,
# `make wasm` builds both (adding the target with rustup) and `make
# wasm-commit` copies them over the committed ones: run it after changing
# web/, web-dither/ or the library (.ci/run fails until it is run).
WASM   ?=
WASM_TARGET := wasm32-unknown-unknown
ifneq ($(TOOL),)
BUILT_WASM := target/$(WASM_TARGET)/wasm/crazy_web.wasm
BUILT_DITHER := target/$(WASM_TARGET)/wasm/crazy_dither_web.wasm
ENGINE     := src/cli/crazy.wasm
DITHER     := src/cli/dither.wasm
endif

# The world: maps/$(NAME).txt and .sym, its texture list and walk script.
NAME   := arena1
START  := --pos 2.5,3.5

# The texture list is the one place that says which picture is which
# texture (and how it is dithered): the pictures to build are read from it.
LIST    := maps/$(NAME).textures
LISTED  := $(shell awk '$$1 !~ /^(\#|default)/ && NF >= 2 {print $$2}' $(LIST))
ASSETS  := $(patsubst ../%,%,$(filter ../assets/%.png,$(LISTED)))
# And the pictures crazy-tools edit saved beside the list (plain names).
BESIDE  := $(foreach p,$(filter %.png,$(LISTED)),$(if $(findstring /,$(p)),,maps/$(p)))
PICTURES := $(ASSETS) $(BESIDE)
BITMAPS := $(patsubst %.png,out/textures/%.bitmap,$(notdir $(PICTURES)))
OPTIONS := $(BITMAPS:.bitmap=.options)
vpath %.png assets maps

# Demo frames: the seed's start, the long hall (its far end is beyond the
# 16-step cap) and a corner of a textured block.
PREVIEWS := out/preview/start.png out/preview/hall.png out/preview/corner.png
out/preview/start.png:  POSE :=
out/preview/hall.png:   POSE := --pos 3.5,16.5 --theta 0
out/preview/corner.png: POSE := --pos 9.5,11.5 --theta 40

.PHONY: all textures map previews walk sheet disk site wasm wasm-commit docs report report-photos clean fuzz asan
# A rule that fails leaves no half-made target behind for the next make.
.DELETE_ON_ERROR:
all: textures map previews walk sheet disk site

ifneq ($(TOOL),)
$(BIN): $(SRC)
	$(CARGO) build --release --locked --quiet
	@touch $@
endif

ifneq ($(TOOL),)
wasm: $(BUILT_WASM) $(BUILT_DITHER)

# One cargo run builds both modules. The picture decoders' panics name
# their files under the registry: CARGO_HOME is written as /cargo, so the
# bytes do not depend on where the builder keeps it (docs/site.md).
WASM_REMAP := --config 'target.$(WASM_TARGET).rustflags=["--remap-path-prefix=$(or $(CARGO_HOME),$(HOME)/.cargo)=/cargo"]'
$(BUILT_WASM): $(filter-out $(ENGINE) $(DITHER),$(SRC)) $(shell find web web-dither -type f)
	rustup target add $(WASM_TARGET) >/dev/null 2>&1 || rustup target list --installed | grep -qx $(WASM_TARGET)
	$(CARGO) build -p crazy-web -p crazy-dither-web --target $(WASM_TARGET) --profile wasm --locked --quiet $(WASM_REMAP)
	@touch $@ $(BUILT_DITHER)

$(BUILT_DITHER): $(BUILT_WASM)

wasm-commit: $(BUILT_WASM) $(BUILT_DITHER)
	cp $(BUILT_WASM) $(ENGINE)
	cp $(BUILT_DITHER) $(DITHER)
endif

textures: $(BITMAPS)

# One texture per picture, and a PNG of what it will look like beside it,
# dithered with the options of its line in the texture list (the list's
# default: -a dbs --shimmer-weight 1, see the list for why). It depends on
# its options, not on the list: a line added or changed remakes only the
# textures whose options it changes.
out/textures/%.bitmap: %.png out/textures/%.options $(TOOL)
	$(BIN) dither --options-from $(LIST) $< -o $@ --png out/textures/$*.png

# Each picture's options from the list (out/textures/<stem>.options),
# each file written only when they change, so its time says when they
# last did. A makefile included is made before anything else (and make
# starts again), so they are all up to date before any texture is looked
# at, with -j too. options.mk itself is empty: its time says when the
# list was last read; one of them missing (a picture that came after its
# line, with an older time) is made with it. Not for the goals that make
# no world.
ifneq ($(filter-out clean wasm wasm-commit fuzz asan report report-photos,$(or $(MAKECMDGOALS),all)),)
include out/textures/options.mk
endif
out/textures/options.mk: $(LIST) $(OPTIONS) $(TOOL)
	$(BIN) dither --options-from $(LIST) $(PICTURES) --stamp out/textures/
	@touch $@
$(OPTIONS): ;

map: out/$(NAME).map

# The map and its key are written together (the key is out/$(NAME).key).
out/$(NAME).map: maps/$(NAME).txt maps/$(NAME).sym $(LIST) $(TOOL)
	$(BIN) mapmake maps/$(NAME).txt --symbols maps/$(NAME).sym --textures $(LIST) -o $@

previews: $(PREVIEWS)

# The frames show the .bitmaps the pipeline built: what the C64 will load;
# each also as a Koala file and as a program that shows it on a C64.
# --max-steps 16 is the seed's cap, given so that the frames show it as
# Crazy draws it (the hall's far end beyond it) without the warning a
# default cap gives when columns run out.
out/preview/%.png: out/$(NAME).map $(LIST) $(BITMAPS) $(TOOL)
	$(BIN) preview --map out/$(NAME).map --textures $(LIST) --built out/textures $(POSE) \
	    --max-steps 16 -o $@ --scale 2 --koala out/preview/$*.koa --viewer out/preview/$*.prg

# The walkthrough: maps/arena1.walk's joystick script played by Crazy's main
# loop (ReadJoy, Animate) past every word on the walls, down the hall beyond
# the step cap and to the animated pillar, with the map from above beside
# each frame; and the map from above alone.
walk: out/walk.gif out/$(NAME)-map.png

WALK := $(BIN) walk --map out/$(NAME).map --textures $(LIST) --built out/textures \
	    --script-file maps/$(NAME).walk $(START) --minimap --max-steps 16

out/walk.gif: out/$(NAME).map maps/$(NAME).walk $(LIST) $(BITMAPS) $(TOOL)
	$(WALK) -o $@

# The demo on a disk: the map, the key, every texture and the start frame's
# viewer (LOAD"START",8 and RUN), with the Slang that loads them. A 1581's
# .d81: the 40 textures take 1,059 blocks, more than a 1541's 664.
disk: out/$(NAME).d81

out/$(NAME).d81: out/$(NAME).map $(LIST) $(BITMAPS) out/preview/start.png $(TOOL)
	$(BIN) disk $(LIST) --map out/$(NAME).map -k out/$(NAME).key --built out/textures \
	    --add out/preview/start.prg -o $@ --slang out/$(NAME)-loadgfx.s

# The world as a web page (out/site/; `crazy-tools serve out/site` serves
# it): the engine in WebAssembly (the binary's own, or WASM's), the map,
# key and textures as the disk has them, starting where the walk starts.
site: out/site/index.html

out/site/index.html: out/$(NAME).map $(LIST) $(BITMAPS) $(WASM) $(TOOL)
	$(BIN) site $(LIST) --map out/$(NAME).map -k out/$(NAME).key --built out/textures $(START) \
	    $(if $(WASM),--wasm $(WASM)) -o out/site

# The four walk frames docs/ shows (docs/walk/; not part of `all`).
docs: out/walk.gif
	rm -rf out/walk-frames
	$(WALK) --frames-dir out/walk-frames
	cp out/walk-frames/frame-00520.png docs/walk/raycaster.png
	cp out/walk-frames/frame-01636.png docs/walk/hall.png
	cp out/walk-frames/frame-01806.png docs/walk/pillar.png
	cp out/walk-frames/frame-02080.png docs/walk/hello-world.png

out/$(NAME)-map.png: maps/$(NAME).txt maps/$(NAME).sym $(LIST) $(BITMAPS) $(TOOL)
	$(BIN) mapmake maps/$(NAME).txt --symbols maps/$(NAME).sym --textures $(LIST) \
	    --built out/textures --png $@

# Every texture beside its source, with its error; and fine patterns
# (assets/photos/fine.textures) by Floyd-Steinberg, the still search and
# the wall setting: whether their lines are kept.
sheet: out/sheet.png out/sheet-fine.png

out/sheet.png: $(LIST) $(PICTURES) $(TOOL)
	$(BIN) sheet $(LIST) -o $@

FINE := assets/photos/fine.textures
out/sheet-fine.png: $(FINE) assets/photos/brick.png assets/photos/gravel.png assets/greybrick.png assets/wood.png $(TOOL)
	$(BIN) sheet $(FINE) --algorithms floyd-steinberg,dbs --shimmer-weights 0,1 -o $@

# Speed against error (about 2 min; `crazy-tools report --quick` is the CI one).
report: $(TOOL)
	$(BIN) report -o out/report

# The same measures on photographs (assets/photos/, with their licences),
# each half (tuning: what weights are set on; test: what the docs quote),
# with the demo's colours and with Pepto's 2001 palette.
report-photos: $(TOOL)
	$(BIN) report --textures assets/photos/test.textures -o out/report-photos-test
	$(BIN) report --textures assets/photos/test.textures --c64-palette pepto -o out/report-photos-test-pepto
	$(BIN) report --textures assets/photos/tuning.textures -o out/report-photos-tuning
	$(BIN) report --textures assets/photos/tuning.textures --c64-palette pepto -o out/report-photos-tuning-pepto

# Coverage-guided fuzzing (needs a nightly toolchain and cargo-fuzz:
# `cargo install cargo-fuzz`): each target FUZZ_SECONDS long, from the
# committed seeds (fuzz/seeds/) and what earlier runs kept (fuzz/corpus/).
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := text_map files engines http_head
fuzz:
	@for t in $(FUZZ_TARGETS); do \
	    mkdir -p fuzz/corpus/$$t && cp -r fuzz/seeds/$$t/. fuzz/corpus/$$t/ && \
	    cargo +nightly fuzz run $$t fuzz/corpus/$$t -- -max_total_time=$(FUZZ_SECONDS) -max_len=4096 || exit 1; \
	done

# The dither tests (the one unsafe module, dither::bands::avx2, among them)
# under AddressSanitizer: needs a nightly toolchain with rust-src
# (`rustup toolchain install nightly --component rust-src`).
asan:
	RUSTFLAGS=-Zsanitizer=address cargo +nightly test --target x86_64-unknown-linux-gnu --lib dither

clean:
	rm -rf out/textures out/site out/$(NAME).* out/$(NAME)-map.png out/$(NAME)-loadgfx.s out/preview out/report out/report-photos out/report-photos-pepto out/walk.gif out/walk-frames out/sheet.png out/sheet-fine.png
