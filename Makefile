# The demo pipeline: assets/ and maps/ in, everything a C64 needs (and
# previews of it) out/. `make` builds the tool first; `make -j` works.
CARGO  ?= cargo
BIN    := target/release/crazy-tools
SRC    := $(shell find src -name '*.rs') Cargo.toml Cargo.lock

ASSETS  := $(wildcard assets/*.png)
BITMAPS := $(patsubst assets/%.png,out/textures/%.bitmap,$(ASSETS))

.PHONY: all textures map clean
all: textures map

$(BIN): $(SRC)
	$(CARGO) build --release --locked --quiet
	@touch $@

textures: $(BITMAPS)

# One texture per picture, and a PNG of what it will look like beside it.
out/textures/%.bitmap: assets/%.png $(BIN)
	$(BIN) dither $< -o $@ --png out/textures/$*.png

map: out/arena1.map

# The map and its key are written together (the key is out/arena1.key).
out/arena1.map: maps/arena1.txt maps/arena1.sym maps/arena1.textures $(BIN)
	$(BIN) mapmake maps/arena1.txt --symbols maps/arena1.sym --textures maps/arena1.textures -o $@

clean:
	rm -rf out/textures out/arena1.* out/preview
