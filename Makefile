# mrlab: `make` regenerates every chapter report that exists from the shipped datasets;
# `make test` runs the whole test suite. Both use the same (release) profile, so the
# dependency graph is compiled once.
#
# Make rules depend on their real inputs: the mrlab binary (rebuilt when any Rust source
# changes) and the datasets each chapter reads. An unchanged chapter is not re-run.

CARGO ?= cargo
CARGO_TARGET_DIR ?= $(CURDIR)/target
export CARGO_TARGET_DIR
BIN := $(CARGO_TARGET_DIR)/release/mrlab
REPORTS := reports
WORK := build

RUST_SOURCES := Cargo.toml Cargo.lock $(shell find pipeline tests -name '*.rs' -o -name 'Cargo.toml' 2>/dev/null) \
	$(wildcard pipeline/mrlab-report/assets/fonts/*)
CATALOG := datasets/catalog.toml
CLAIMS := datasets/thesis/published_claims.csv

# Chapters this version builds, and the inputs each one reads (shipped datasets, plus the real
# external datasets when ../shared/data is present).
CHAPTERS := ch4 ch5 ch6 ch7 ch8
CHAPTER_RESULTS := $(foreach c,$(CHAPTERS),$(REPORTS)/results/$(c).json)
CH4_INPUTS := $(wildcard datasets/thesis/table_4_*.csv) $(wildcard datasets/reconstructed/*.txt) $(CLAIMS) \
	$(wildcard ../shared/data/saberi-mr-flowcurves/flowcurves.csv)
CH5_INPUTS := $(wildcard datasets/thesis/table_5_*.csv) $(wildcard datasets/reconstructed/rig/*.csv) datasets/rig/ME5mm3Hz.toml $(CLAIMS) \
	$(wildcard ../shared/data/quiroz-mr-damper/preprocessed/*.txt) $(wildcard ../shared/data/quiroz-mr-damper/raw/ME5mm3Hz.txt)
CH6_INPUTS := $(wildcard datasets/thesis/table_6_*.csv) $(wildcard datasets/params/ch6/*.toml) datasets/materials/sae1018_femm.csv \
	datasets/peers/ch6/getdp_result.csv datasets/peers/ch6/getdp_nonlinear.csv $(wildcard datasets/peers/ch6/bh/*.csv) $(CLAIMS)
CH7_INPUTS := $(wildcard datasets/thesis/table_7_*.csv) $(wildcard datasets/params/ch7/*.toml) $(wildcard datasets/reconstructed/rig/*.csv) \
	datasets/peers/ch7/freefem_result.csv $(CLAIMS)
CH8_INPUTS := $(wildcard datasets/thesis/table_8_*.csv) datasets/params/ch8.toml $(CLAIMS) \
	$(wildcard ../shared/data/opencrg-belgian-block/belgian_block.crg)

.PHONY: all index test lint bench clean lab $(CHAPTERS) help

all: $(REPORTS)/index.html

help:
	@echo "make          regenerate every chapter report and reports/index.html"
	@echo "make chN      regenerate one chapter (available: $(CHAPTERS))"
	@echo "make test     run the whole test suite"
	@echo "make lint     rustfmt check and clippy with warnings as errors (every target, benches included)"
	@echo "make bench    run the benchmarks (Rust vs Python peers, figures for the README)"
	@echo "make lab DATA=folder [BASELINE=earlier-out] [LAB_OUT=out]"
	@echo "              re-fit every instrument file in a folder (default: a demo folder from ../shared/data)"
	@echo "make clean    remove generated reports and intermediate files"

$(BIN): $(RUST_SOURCES)
	$(CARGO) build --release --locked -p mrlab
	@touch $@

# one rule per chapter: results JSON, HTML and figures are written together
$(REPORTS)/results/%.json: $(BIN) $(CATALOG)
	$(BIN) report $* --out $(REPORTS) --work $(WORK)

$(REPORTS)/results/ch4.json: $(CH4_INPUTS)
$(REPORTS)/results/ch5.json: $(CH5_INPUTS)
$(REPORTS)/results/ch6.json: $(CH6_INPUTS)
$(REPORTS)/results/ch7.json: $(CH7_INPUTS)
# chapter 8 also writes $(REPORTS)/ch8.rrd (the rerun recording of its showcase runs), and runs
# the damper model chapter 5 saves in $(REPORTS)/models/ (when the real records are present)
$(REPORTS)/results/ch8.json: $(CH8_INPUTS) $(REPORTS)/results/ch5.json

$(CHAPTERS): %: $(REPORTS)/results/%.json

index: $(REPORTS)/index.html

$(REPORTS)/index.html: $(BIN) $(CLAIMS) $(CATALOG) $(CHAPTER_RESULTS)
	$(BIN) report index --out $(REPORTS) --work $(WORK)

# every test that skips (no ../shared/data, no Chromium) appends a line to SKIP_LOG; the count is
# printed after the run, since the harness hides the notices of passing tests
SKIP_LOG := $(CARGO_TARGET_DIR)/skipped-tests.txt
test: $(BIN)
	@rm -f $(SKIP_LOG)
	@MRLAB_BIN=$(BIN) MRLAB_SKIP_LOG=$(SKIP_LOG) $(CARGO) test --release --locked --workspace --no-fail-fast; \
	status=$$?; \
	if [ -s $(SKIP_LOG) ]; then \
	  echo "make test: $$(cut -f1 $(SKIP_LOG) | sort -u | wc -l) tests skipped (no ../shared/data or no Chromium; listed with the reason in $(SKIP_LOG))"; \
	else echo "make test: no test skipped"; fi; \
	exit $$status

# `make lab DATA=folder [BASELINE=earlier-output] [LAB_OUT=folder]`: one command from a folder
# of instrument files to re-fitted models and a report (exit 3: some files were skipped, see the
# report). Without DATA, a demonstration folder is assembled from ../shared/data.
LAB_DEMO := $(WORK)/lab-demo
DATA ?= $(LAB_DEMO)
LAB_OUT ?= $(REPORTS)/lab
lab: $(BIN)
ifeq ($(DATA),$(LAB_DEMO))
	scripts/lab-demo.sh $(LAB_DEMO)
endif
	$(BIN) lab $(DATA) --out $(LAB_OUT) $(if $(BASELINE),--baseline $(BASELINE))

# formatting (rustfmt.toml) and clippy on every target, benches and tests included, warnings as
# errors; tests may unwrap (clippy.toml and their crate roots say so)
lint:
	$(CARGO) fmt --all --check
	$(CARGO) clippy --release --locked --workspace --all-targets -- -D warnings

bench: $(BIN)
	MRLAB_BIN=$(BIN) pipeline/mrlab-bench/run.sh

clean:
	rm -rf $(REPORTS)/*.html $(REPORTS)/*.png $(REPORTS)/*.rrd $(REPORTS)/results $(REPORTS)/figures $(REPORTS)/models $(REPORTS)/lab $(WORK)
