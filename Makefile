# The project's commands. `make demo` and `make test` do all the set-up on a
# fresh Debian 12: they first install the Debian packages that are missing.

# Debian packages the build and the tests need: the -sys crates bind the
# system Ipopt and NLopt with bindgen (libclang); python3-pip fetches the
# public robot models the kinematics tests load; chromium renders the
# viewer in its test.
DEB_PACKAGES := coinor-libipopt-dev libnlopt-dev libclang-dev pkg-config gcc make python3 python3-pip chromium

CARGO ?= cargo
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: deps demo test bench check-memory lint fmt doc clean

# $(call apt_install,TARGET,PACKAGES): apt-get install the PACKAGES that are
# not installed yet.
define apt_install
	@missing=""; for p in $(2); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make $(1): installing$$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "make $(1): Debian packages present"; fi
endef

## Install the Debian packages that are missing (apt-get, only if needed).
deps:
	$(call apt_install,deps,$(DEB_PACKAGES))
	@command -v $(CARGO) >/dev/null || { echo "make deps: cargo not found; install Rust from https://rustup.rs"; exit 1; }
	@scripts/fetch-robot-models.sh

## Build in release mode and run the main job: the dual-arm scene solved
## with MOTT constraints in safe mode; the filmstrip, the convergence plot
## and the interactive viewer go to target/demo.
demo: deps
	$(CARGO) build --release --bins
	./target/release/mott solve dual_arm --out target/demo
	@echo "make demo: pictures in target/demo (filmstrip.png, convergence.png); open target/demo/viewer.html in a browser"

## The whole test suite: formatting, lints, unit, integration and doc tests.
test: deps
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) test --workspace --all-targets
	$(CARGO) test --workspace --doc

## Benchmarks (release build); figures go to docs/benchmarks.md by hand.
## The last line is the paper's table: four scenes, three methods, median
## of three safe solves each.
bench: deps
	$(CARGO) bench -p mott-program --bench chain
	$(CARGO) bench -p mott-kinematics --bench fk
	$(CARGO) bench -p mott-geometry --bench dense
	$(CARGO) build --release --bins
	./target/release/mott bench --runs 3

## Valgrind memcheck of the tests that cross into C (Ipopt, NLopt, the
## panics caught in callbacks, 8 threads, a whole solve): no invalid read
## or write, no block definitely lost. Measured 15 minutes on 2 cores under
## load; `scripts/check-memory.sh --quick` skips the two slowest jobs.
check-memory: deps
	$(call apt_install,check-memory,valgrind)
	scripts/check-memory.sh

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

fmt:
	$(CARGO) fmt --all

doc:
	$(CARGO) doc --workspace --no-deps

clean:
	$(CARGO) clean
