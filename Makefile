# fiberfluid: plain GNU Makefile.
#   make                 build/libfiberfluid.a and build/libfiberfluid.so (soname libfiberfluid.so.0.MINOR)
#   make test            build and run the Check suites (installs the dependencies that are missing)
#   make test SANITIZE=1 the same under AddressSanitizer + UndefinedBehaviorSanitizer (build/san/)
#   make examples demo bench install PREFIX=...
#   make SUITESPARSE=0   build without SuiteSparse (build/nosparse/, build/san-nosparse/)
#   make bitwise         every case of tests/bitwise/ as hex floats into build/bitwise/now.txt;
#                        make bitwise-base REV=<rev> compares it bit for bit with <rev>'s library
#   make coverage        the Check suite under gcov, and the line coverage of src/ (gcovr)
#   make wheel           the Python package as a manylinux wheel in build/wheel/ (scripts/wheel.sh;
#                        tests/wheel/run.sh tests it with the system libraries hidden)

PREFIX     ?= /usr/local
CC         ?= cc
SANITIZE   ?= 0
SUITESPARSE ?= 1

# The version has one source, include/fiberfluid.h. While the major version is 0 the soname
# carries major.minor (a minor version may break the ABI), from 1 on the major version alone.
# (HASH: a literal # inside $(shell) starts a comment in GNU make before 4.3.)
HASH       := \#
version_of = $(shell sed -n 's/^$(HASH)define FBF_VERSION_$(1) *\([0-9][0-9]*\).*/\1/p' include/fiberfluid.h)
VMAJOR     := $(call version_of,MAJOR)
VMINOR     := $(call version_of,MINOR)
VERSION    := $(VMAJOR).$(VMINOR).$(call version_of,PATCH)
$(if $(and $(VMAJOR),$(VMINOR)),,$(error cannot read FBF_VERSION_* from include/fiberfluid.h))
SOMAJOR    := $(if $(filter 0,$(VMAJOR)),$(VMAJOR).$(VMINOR),$(VMAJOR))

ifeq ($(SUITESPARSE),1)
SPARSE_DEF := -DFBF_HAVE_SUITESPARSE=1 -I/usr/include/suitesparse
SPARSE_LIB := -lcholmod -lklu -lamd -lcolamd -lbtf -lsuitesparseconfig
NOSPARSE   :=
SPARSE_HDR := cholmod.h klu.h
else
SPARSE_DEF := -DFBF_HAVE_SUITESPARSE=0
SPARSE_LIB :=
NOSPARSE   := nosparse
SPARSE_HDR :=
endif

ifeq ($(SANITIZE),1)
BUILD      ?= build/san$(if $(NOSPARSE),-$(NOSPARSE))
OPT        := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
LDSAN      := -fsanitize=address,undefined
else
BUILD      ?= build$(if $(NOSPARSE),/$(NOSPARSE))
OPT        := -O2 -g
LDSAN      :=
endif

WARN       := -std=c99 -Wall -Wextra -Wpedantic -Werror
# GCC only: -fno-tree-loop-distribute-patterns. GCC 12.2 (Debian 12's) at -O2 turns a loop that
# copies a[k] out and then overwrites a[k] into a memset before the memcpy, through pointers it
# cannot see the origin of (tests/test_geometry.c, copy_before_overwrite); loops stay loops.
GCC_FIX    := $(if $(shell $(CC) --version 2>/dev/null | grep 'Free Software Foundation'),-fno-tree-loop-distribute-patterns)
# -fno-math-errno: the library never reads errno, and it lets sqrt loops vectorise.
# -MMD -MP: each object depends on the headers it includes (build/.../*.d).
DEPFLAGS   := -MMD -MP
CFLAGS_ALL := $(WARN) $(OPT) $(GCC_FIX) -fno-math-errno -fPIC -fvisibility=hidden -Iinclude -Isrc $(SPARSE_DEF) $(DEPFLAGS) $(CFLAGS)
LIBS       := $(strip $(SPARSE_LIB) -lccd -lm)

SRC        := $(wildcard src/*.c)
OBJ        := $(patsubst src/%.c,$(BUILD)/obj/%.o,$(SRC))

STATIC     := $(BUILD)/libfiberfluid.a
SHARED     := $(BUILD)/libfiberfluid.so.$(VERSION)

TEST_SRC   := $(wildcard tests/*.c)
TEST_OBJ   := $(patsubst tests/%.c,$(BUILD)/tests/%.o,$(TEST_SRC)) $(BUILD)/tests/breast_study.o
TEST_BIN   := $(BUILD)/tests/fbf-tests
CHECK_LIBS  = $(shell pkg-config --libs check 2>/dev/null || echo -lcheck -lsubunit -lrt -pthread)

EXAMPLES   := $(patsubst examples/%.c,$(BUILD)/examples/%,$(wildcard examples/*.c))
EX_COMMON  := $(wildcard examples/common/*.c)
BENCH_BIN  := $(BUILD)/bench/fbf-bench
BENCH_OBJ  := $(patsubst bench/%.c,$(BUILD)/bench/%.o,$(wildcard bench/*.c))
BENCH_LIBS := -lopenblas -llapacke

# The headers whose absence makes `make deps` run scripts/deps.sh (which installs only the
# Debian packages that are missing); when all are found nothing is run.
DEPS_HDR   := check.h ccd/ccd.h $(SPARSE_HDR)
BENCH_HDR  := $(DEPS_HDR) cblas.h lapacke.h

.PHONY: all lib test test-c check examples demo bench deps deps-bench install clean
all: lib
lib: $(STATIC) $(BUILD)/libfiberfluid.so

$(BUILD)/obj/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(STATIC): $(OBJ)
	@rm -f $@
	ar rcs $@ $^

$(SHARED): $(OBJ)
	$(CC) -shared -Wl,-soname,libfiberfluid.so.$(SOMAJOR) $(LDSAN) $(LDFLAGS) -o $@ $^ $(LIBS)

$(BUILD)/libfiberfluid.so: $(SHARED)
	ln -sf libfiberfluid.so.$(VERSION) $(BUILD)/libfiberfluid.so.$(SOMAJOR)
	ln -sf libfiberfluid.so.$(VERSION) $@

# missing_headers HEADERS: a shell loop that sets $$missing to the headers the compiler lacks.
missing_headers = missing=""; for h in $(1); do \
	    printf '\043include <%s>\n' "$$h" | $(CC) $(CPPFLAGS) $(CFLAGS) $(SPARSE_DEF) -E -x c - >/dev/null 2>&1 || \
	        missing="$$missing $$h"; done

deps:
	@$(call missing_headers,$(DEPS_HDR)); \
	if [ -n "$$missing" ]; then echo "missing:$$missing"; sh scripts/deps.sh; fi

deps-bench:
	@$(call missing_headers,$(BENCH_HDR)); \
	if [ -n "$$missing" ]; then echo "missing:$$missing"; sh scripts/deps.sh --bench; fi

# Tests may include private headers from src/ and link the static library.
$(BUILD)/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Itests -Iexamples/common -c $< -o $@

$(BUILD)/tests/breast_study.o: examples/common/breast_study.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(TEST_BIN): $(TEST_OBJ) $(STATIC)
	$(CC) $(LDSAN) $(LDFLAGS) -o $@ $(TEST_OBJ) $(STATIC) $(CHECK_LIBS) $(LIBS) -lpthread

# FBF_MESHES: where the public test meshes are (../shared/meshes beside the checkout).
FBF_MESHES ?= $(abspath ../shared/meshes)
test-c: deps
	@$(MAKE) --no-print-directory $(TEST_BIN) $(BUILD)/libfiberfluid.so
	@test -d $(BUILD)/locale/de_DE.UTF-8 || { mkdir -p $(BUILD)/locale && \
	    localedef -i de_DE -f UTF-8 $(BUILD)/locale/de_DE.UTF-8 >/dev/null 2>&1; } || \
	    echo "test: no de_DE locale (localedef): the select suite skips its locale check"
	LOCPATH=$(BUILD)/locale FBF_MESHES=$(FBF_MESHES) $(TEST_BIN)
	FBF_LIBS='$(LIBS)' sh tests/embedding.sh $(BUILD)

# The select suite reads numbers under a German locale (a decimal comma) when one is compiled:
# localedef puts de_DE into $(BUILD)/locale (LOCPATH) where the system has the locale sources.
# make test-c: the Check suite and the embedding checks alone (CI's SUITESPARSE=0 run: the C++
# and command-line tests do not depend on the solvers).
test check: test-c
	@$(MAKE) --no-print-directory BUILD=$(BUILD) test-cpp
	@$(MAKE) --no-print-directory BUILD=$(BUILD) test-cli
	$(if $(PYTHON_TESTS),@$(MAKE) --no-print-directory test-python)

# Examples use only the public headers (no -Isrc) plus the helpers in examples/common/.
EX_CFLAGS  := $(WARN) $(OPT) $(GCC_FIX) -Iinclude -Iexamples/common $(DEPFLAGS) $(CFLAGS)
EX_OBJ     := $(patsubst examples/common/%.c,$(BUILD)/examples/common/%.o,$(EX_COMMON))
$(BUILD)/examples/common/%.o: examples/common/%.c
	@mkdir -p $(dir $@)
	$(CC) $(EX_CFLAGS) -c $< -o $@

$(BUILD)/examples/%.o: examples/%.c
	@mkdir -p $(dir $@)
	$(CC) $(EX_CFLAGS) -c $< -o $@

$(BUILD)/examples/%: $(BUILD)/examples/%.o $(EX_OBJ) $(STATIC)
	$(CC) $(LDSAN) $(LDFLAGS) -o $@ $< $(EX_OBJ) $(STATIC) $(LIBS)

examples: $(EXAMPLES)

demo: deps
	@$(MAKE) --no-print-directory $(BUILD)/examples/sphere
	$(BUILD)/examples/sphere out

$(BUILD)/bench/%.o: bench/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -O3 -c $< -o $@

$(BENCH_BIN): $(BENCH_OBJ) $(STATIC)
	$(CC) $(LDFLAGS) -o $@ $(BENCH_OBJ) $(STATIC) $(BENCH_LIBS) $(LIBS)

bench: deps-bench
	@$(MAKE) --no-print-directory $(BENCH_BIN)
	FBF_MESHES=$(FBF_MESHES) $(BENCH_BIN)

# --- install and uninstall ---
# make install [DESTDIR=...] [PREFIX=/usr/local] [LIBDIR=$(PREFIX)/lib] [INCLUDEDIR=...] [BINDIR=...]
#   the headers (fiberfluid.h, fiberfluid.hpp, fiberfluid/*.h) into INCLUDEDIR, both libraries,
#   fiberfluid.pc and fiberfluid-static.pc (LIBDIR/pkgconfig) and the CMake package (LIBDIR/cmake/fiberfluid/, made from
#   cmake/*.cmake.in) into LIBDIR, and the command-line program $(CLI_BIN) into BINDIR when the
#   Makefile defines CLI_BIN. make uninstall, with the same variables, removes exactly those
#   files (and the two folders of fiberfluid's own, when empty).
LIBDIR     ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
BINDIR     ?= $(PREFIX)/bin
FBF_SUBHDR := $(notdir $(wildcard include/fiberfluid/*.h))
FBF_EMPTY  :=
FBF_SPACE  := $(FBF_EMPTY) $(FBF_EMPTY)
COMMA      := ,
# fbf_rel DIR: DIR relative to PREFIX when it is below it ("lib"), else DIR (absolute).
fbf_rel     = $(patsubst $(PREFIX)/%,%,$(1))
# The .pc file's folders: $${prefix}/lib, or absolute when not below PREFIX.
fbf_pcdir   = $(if $(filter /%,$(call fbf_rel,$(1))),$(1),$${prefix}/$(call fbf_rel,$(1)))
# The CMake package finds its prefix from its own folder, <libdir>/cmake/fiberfluid: LIBDIR's
# depth below PREFIX as ../.. (empty when LIBDIR is not below PREFIX; the include folder is then
# written absolute, as it is when it is not below PREFIX itself).
FBF_LIB_TO_PREFIX = $(if $(filter /%,$(call fbf_rel,$(LIBDIR))),,$(subst $(FBF_SPACE),/,$(strip \
                    $(foreach c,$(subst /, ,$(call fbf_rel,$(LIBDIR))),..))))
FBF_CMAKE_INCDIR = $(if $(and $(FBF_LIB_TO_PREFIX),$(filter-out /%,$(call fbf_rel,$(INCLUDEDIR)))),$(strip \
                   $(call fbf_rel,$(INCLUDEDIR))),$(INCLUDEDIR))
FBF_SIZEOF_VOID_P = $(shell echo __SIZEOF_POINTER__ | $(CC) -E -P -x c - 2>/dev/null | tr -d ' ')
FBF_CMAKE_FILES := $(BUILD)/cmake/fiberfluid-config.cmake $(BUILD)/cmake/fiberfluid-config-version.cmake

# Made again at every install (fbf-always): they hold PREFIX and LIBDIR, which may differ from
# the last time.
.PHONY: fbf-always uninstall
# fiberfluid.pc (the shared library) and fiberfluid-static.pc (libfiberfluid.a by its full path and
# the libraries it needs: `pkg-config --libs fiberfluid-static` is a static link of fiberfluid,
# which `pkg-config --static --libs fiberfluid` cannot be: it keeps Libs' -lfiberfluid, and the
# linker takes the .so). PC_RPATH=1 (the default unless PREFIX is /usr) adds -Wl,-rpath,$${libdir}
# to fiberfluid.pc's Libs, so a program built with its flags starts from any prefix without
# LD_LIBRARY_PATH; PC_RPATH=0 leaves it out (docs/embedding.md). The CMake build writes the same
# files from the same templates, cmake/*.pc.in.
PC_RPATH   ?= $(if $(filter /usr /usr/,$(PREFIX)),0,1)
FBF_PC_FILES := $(BUILD)/fiberfluid.pc $(BUILD)/fiberfluid-static.pc
$(FBF_PC_FILES): $(BUILD)/%.pc: cmake/%.pc.in fbf-always
	@mkdir -p $(dir $@)
	sed -e 's|@FBF_PC_PREFIX@|$(PREFIX)|g' -e 's|@FBF_PC_LIBDIR@|$(call fbf_pcdir,$(LIBDIR))|g' \
	    -e 's|@FBF_PC_INCLUDEDIR@|$(call fbf_pcdir,$(INCLUDEDIR))|g' -e 's|@FBF_VERSION@|$(VERSION)|g' \
	    -e 's|@FBF_PC_LIBS_PRIVATE@|$(LIBS)|g' \
	    -e 's|@FBF_PC_RPATH@|$(if $(filter 1,$(PC_RPATH)), -Wl$(COMMA)-rpath$(COMMA)$${libdir})|g' $< > $@

$(FBF_CMAKE_FILES): $(BUILD)/cmake/%.cmake: cmake/%.cmake.in fbf-always
	@mkdir -p $(dir $@)
	sed -e 's|@FBF_VERSION@|$(VERSION)|g' -e 's|@FBF_SOMAJOR@|$(SOMAJOR)|g' \
	    -e 's|@FBF_LIB_TO_PREFIX@|$(FBF_LIB_TO_PREFIX)|g' -e 's|@FBF_CMAKE_INCLUDEDIR@|$(FBF_CMAKE_INCDIR)|g' \
	    -e 's|@FBF_STATIC_LIBS@|$(subst $(FBF_SPACE),;,$(patsubst -l%,%,$(LIBS)))|g' \
	    -e 's|@FBF_SIZEOF_VOID_P@|$(FBF_SIZEOF_VOID_P)|g' $< > $@

# CLI_BIN may be defined further down the Makefile than this rule, where a prerequisite would
# already have been expanded (empty): the recipe, expanded when it runs, builds it in that case.
install: lib $(FBF_PC_FILES) $(FBF_CMAKE_FILES) $(if $(CLI_BIN),$(CLI_BIN))
	$(if $(CLI_BIN),@$(MAKE) --no-print-directory $(CLI_BIN))
	install -d $(DESTDIR)$(INCLUDEDIR)/fiberfluid $(DESTDIR)$(LIBDIR)/pkgconfig $(DESTDIR)$(LIBDIR)/cmake/fiberfluid
	install -m 644 include/fiberfluid.h include/fiberfluid.hpp $(DESTDIR)$(INCLUDEDIR)/
	install -m 644 $(addprefix include/fiberfluid/,$(FBF_SUBHDR)) $(DESTDIR)$(INCLUDEDIR)/fiberfluid/
	install -m 644 $(STATIC) $(DESTDIR)$(LIBDIR)/
	install -m 755 $(SHARED) $(DESTDIR)$(LIBDIR)/
	ln -sf libfiberfluid.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libfiberfluid.so.$(SOMAJOR)
	ln -sf libfiberfluid.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libfiberfluid.so
	install -m 644 $(FBF_PC_FILES) $(DESTDIR)$(LIBDIR)/pkgconfig/
	install -m 644 $(FBF_CMAKE_FILES) $(DESTDIR)$(LIBDIR)/cmake/fiberfluid/
	$(if $(CLI_BIN),install -d $(DESTDIR)$(BINDIR))
	$(if $(CLI_BIN),install -m 755 $(CLI_BIN) $(DESTDIR)$(BINDIR)/)

uninstall:
	rm -f $(DESTDIR)$(INCLUDEDIR)/fiberfluid.h $(DESTDIR)$(INCLUDEDIR)/fiberfluid.hpp
	rm -f $(addprefix $(DESTDIR)$(INCLUDEDIR)/fiberfluid/,$(FBF_SUBHDR))
	rm -f $(addprefix $(DESTDIR)$(LIBDIR)/,libfiberfluid.a libfiberfluid.so.$(VERSION) \
	    libfiberfluid.so.$(SOMAJOR) libfiberfluid.so)
	rm -f $(addprefix $(DESTDIR)$(LIBDIR)/pkgconfig/,$(notdir $(FBF_PC_FILES)))
	rm -f $(addprefix $(DESTDIR)$(LIBDIR)/cmake/fiberfluid/,$(notdir $(FBF_CMAKE_FILES)))
	$(if $(CLI_BIN),rm -f $(DESTDIR)$(BINDIR)/$(notdir $(CLI_BIN)))
	for d in $(DESTDIR)$(INCLUDEDIR)/fiberfluid $(DESTDIR)$(LIBDIR)/cmake/fiberfluid; do \
	    if [ -d "$$d" ]; then rmdir "$$d" 2>/dev/null || echo "uninstall: kept $$d (not empty)"; fi; \
	done
# --- end of install and uninstall ---

clean:
	rm -rf build

# --- valgrind and ThreadSanitizer ---
# make valgrind  one suite under valgrind memcheck (VALGRIND_SUITES, default solvers: every solver,
#                CHOLMOD and KLU included, through the body API), in build/valgrind/
# make tsan      the embed suite, whose two_bodies_in_two_threads steps two bodies in two threads,
#                built with -fsanitize=thread, in build/tsan/
# Both exit non-zero on a finding and end with a one-line summary.
#
# CK_FORK=no in both: Check runs every test in the one process the tool watches, so a finding in
# any test sets the exit status make sees, the leak check runs once over the whole suite instead
# of in each forked child (which exits without freeing Check's state), and Check's timeouts (which
# need a fork) do not kill tests that memcheck slows down some 50 times. (--trace-children would not
# be the alternative: valgrind follows a fork without an exec anyway; it is about exec.)
#
# valgrind: the normal flags (-O2 -g) in a build of its own. No -DFBF_LU_NO_DISPATCH is needed:
# valgrind 3.19 has no AVX-512 and its virtual CPUID says so, so __builtin_cpu_supports in
# src/dense_kernels.c picks the AVX2+FMA kernels under valgrind (ASan runs the AVX-512 ones). On a
# valgrind whose CPUID lies, `make valgrind CFLAGS=-DFBF_LU_NO_DISPATCH` builds only the baseline.
# Memcheck errors exit 99 (test failures exit 1). Leaks count when "definitely lost" (and are shown
# with what they hold): libgomp keeps its pool threads' TLS blocks, which are "possibly lost".
VALGRIND_BUILD  ?= build/valgrind$(if $(NOSPARSE),-$(NOSPARSE))
VALGRIND_SUITES ?= solvers
VALGRIND_FLAGS  ?= -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
                   --show-leak-kinds=definite,indirect --track-origins=yes --num-callers=30
# tsan: -fsanitize=thread through CFLAGS and LDFLAGS (SANITIZE stays 0) at the normal -O2 -g (at
# -O1, GCC 12 with -fsanitize=thread warns a false -Wmaybe-uninitialized in src/mesh_obj.c, an error
# under -Werror). halt_on_error: the first report ends the run with exit 66. tests/tsan.supp
# suppresses libgomp and OpenBLAS only (the reasons are in the file); $TSAN_OPTIONS may add more.
TSAN_BUILD      ?= build/tsan$(if $(NOSPARSE),-$(NOSPARSE))
TSAN_SUITES     ?= embed interactive:clone haptic:threads
TSAN_OPTS       := suppressions=$(CURDIR)/tests/tsan.supp:halt_on_error=1:exitcode=66:second_deadlock_stack=1

# The validation table (docs/validation.md): both models against the FEM references of
# validation/data at the coarse and the fine meshes (2562 vertices: about 15 minutes).
.PHONY: validation
validation: deps $(BUILD)/tests/fbf-tests
	$(BUILD)/tests/fbf-tests --validation-table --fine

.PHONY: valgrind tsan deps-valgrind
deps-valgrind:
	@command -v valgrind >/dev/null 2>&1 || { echo "missing: valgrind"; sh scripts/deps.sh --valgrind; }

valgrind: deps deps-valgrind
	@$(MAKE) --no-print-directory BUILD=$(VALGRIND_BUILD) SANITIZE=0 $(VALGRIND_BUILD)/tests/fbf-tests
	@start=$$(date +%s); for s in $(VALGRIND_SUITES); do \
	    echo "valgrind memcheck: $(VALGRIND_BUILD)/tests/fbf-tests $$s"; \
	    CK_FORK=no FBF_MESHES=$(FBF_MESHES) valgrind $(VALGRIND_FLAGS) $(VALGRIND_BUILD)/tests/fbf-tests $$s; \
	    rc=$$?; \
	    if [ $$rc = 99 ]; then echo "valgrind: FAILED, memcheck errors in suite $$s (above)"; exit 1; fi; \
	    if [ $$rc != 0 ]; then echo "valgrind: FAILED, suite $$s failed under memcheck (exit $$rc)"; exit 1; fi; \
	done; echo "valgrind: memcheck clean on suite(s) $(VALGRIND_SUITES) in $$(($$(date +%s) - start)) s"

tsan: deps
	@$(MAKE) --no-print-directory BUILD=$(TSAN_BUILD) SANITIZE=0 \
	    CFLAGS='-fsanitize=thread -fno-omit-frame-pointer $(CFLAGS)' LDFLAGS='-fsanitize=thread $(LDFLAGS)' \
	    $(TSAN_BUILD)/tests/fbf-tests
	@start=$$(date +%s); for s in $(TSAN_SUITES); do \
	    suite=$${s%%:*}; tcase=$${s#$$suite}; tcase=$${tcase#:}; \
	    echo "ThreadSanitizer: $(TSAN_BUILD)/tests/fbf-tests $$suite $${tcase:+(test case $$tcase)}"; \
	    env $${tcase:+CK_RUN_CASE=$$tcase} CK_FORK=no FBF_MESHES=$(FBF_MESHES) TSAN_OPTIONS="$(TSAN_OPTS):$$TSAN_OPTIONS" \
	        $(TSAN_BUILD)/tests/fbf-tests $$suite; \
	    rc=$$?; \
	    if [ $$rc = 66 ]; then echo "tsan: FAILED, ThreadSanitizer report in suite $$s (above)"; exit 1; fi; \
	    if [ $$rc != 0 ]; then echo "tsan: FAILED, suite $$s failed under ThreadSanitizer (exit $$rc)"; exit 1; fi; \
	done; echo "tsan: no ThreadSanitizer report on suite(s) $(TSAN_SUITES) in $$(($$(date +%s) - start)) s"
# --- end of valgrind and ThreadSanitizer ---

# The header dependencies that -MMD wrote (none before the first build).
-include $(wildcard $(BUILD)/obj/*.d $(BUILD)/tests/*.d $(BUILD)/examples/*.d \
                    $(BUILD)/examples/common/*.d $(BUILD)/bench/*.d)

# --- fuzzing (tests/fuzz/) ---
# make fuzz [FUZZ_SECONDS=60]: the libFuzzer targets of tests/fuzz/ (see tests/fuzz/README.md),
# built with clang (scripts/deps.sh --fuzz installs it when it is missing) into build/fuzz/, the
# library's sources included, under AddressSanitizer and UndefinedBehaviorSanitizer. Each target
# runs FUZZ_SECONDS on build/fuzz/corpus/<target>/, a scratch copy of tests/fuzz/corpus/<target>/
# that keeps what the previous runs found; a crash, a failed check, a leak or a timeout stops make
# with the input in build/fuzz/artifacts/<target>/. FUZZ_SEED (default 1) makes a run repeat
# the same inputs in the same order, so CI's 60 s are the prefix of a run that passed here;
# FUZZ_SEED=0 lets libFuzzer pick a new seed each run (for long hunts).
.PHONY: fuzz deps-fuzz
FUZZ_CC        ?= clang
FUZZ_SECONDS   ?= 60
FUZZ_SEED      ?= 1
FUZZ_DIR       := build/fuzz$(if $(NOSPARSE),-$(NOSPARSE))
FUZZ_CFLAGS    := $(filter-out -Werror,$(WARN)) -O1 -g -fno-omit-frame-pointer \
                  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all \
                  -fno-math-errno -Iinclude -Isrc $(SPARSE_DEF) $(DEPFLAGS)
FUZZ_LDFLAGS   := -fsanitize=fuzzer,address,undefined
FUZZ_LIB_OBJ   := $(patsubst src/%.c,$(FUZZ_DIR)/obj/%.o,$(SRC))
FUZZ_BINS      := $(FUZZ_DIR)/fuzz_obj $(FUZZ_DIR)/fuzz_api
FUZZ_ENV       := ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
FUZZ_FLAGS      = -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=2048 \
                  -seed=$(FUZZ_SEED) -print_final_stats=1

$(FUZZ_DIR)/obj/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@

$(FUZZ_BINS:=.o): $(FUZZ_DIR)/%.o: tests/fuzz/%.c
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -Itests/fuzz -c $< -o $@

$(FUZZ_BINS): $(FUZZ_DIR)/%: $(FUZZ_DIR)/%.o $(FUZZ_LIB_OBJ)
	$(FUZZ_CC) $(FUZZ_LDFLAGS) $(LDFLAGS) -o $@ $< $(FUZZ_LIB_OBJ) $(LIBS)

# clang with libFuzzer, or scripts/deps.sh --fuzz (which installs only what is missing).
deps-fuzz:
	@printf 'int LLVMFuzzerTestOneInput(const char *d, unsigned long n) { return d && n; }\n' | \
	    $(FUZZ_CC) -fsanitize=fuzzer -x c - -o /dev/null >/dev/null 2>&1 || \
	    { echo "missing: $(FUZZ_CC) with libFuzzer"; sh scripts/deps.sh --fuzz; }

fuzz: deps deps-fuzz
	@$(MAKE) --no-print-directory $(FUZZ_BINS)
	@for t in obj api; do \
	    mkdir -p $(FUZZ_DIR)/corpus/$$t $(FUZZ_DIR)/artifacts/$$t && \
	    cp tests/fuzz/corpus/$$t/* $(FUZZ_DIR)/corpus/$$t/ || exit 1; done
	$(FUZZ_ENV) $(FUZZ_DIR)/fuzz_obj $(FUZZ_FLAGS) -max_len=8192 -dict=tests/fuzz/obj.dict \
	    -artifact_prefix=$(FUZZ_DIR)/artifacts/obj/ $(FUZZ_DIR)/corpus/obj
	$(FUZZ_ENV) $(FUZZ_DIR)/fuzz_api $(FUZZ_FLAGS) -max_len=512 -dict=tests/fuzz/api.dict \
	    -artifact_prefix=$(FUZZ_DIR)/artifacts/api/ $(FUZZ_DIR)/corpus/api

-include $(wildcard $(FUZZ_DIR)/obj/*.d $(FUZZ_DIR)/*.d)
# --- end of fuzzing ---

# --- C++ (include/fiberfluid.hpp) ---
# make test-cpp  builds examples/cpp/liver_drag and tests/cpp/test_hpp with $(CXX) -std=c++17
#                (every warning an error), tests/cpp/test_hpp_noexcept also with -fno-exceptions,
#                all against $(STATIC) with the build's $(OPT) and $(LDSAN) (so `make test
#                SANITIZE=1` runs them under the sanitizers, in build/san/), and runs them; then
#                checks that the header compiles alone as C++17 and C++20 and with
#                -DFBF_NO_EXCEPTIONS, and that a throwing call does not compile without
#                exceptions.
CXX_WARN    := -std=c++17 -Wall -Wextra -Wpedantic -Werror
CXX_FLAGS_ALL := $(CXX_WARN) $(OPT) -Iinclude $(DEPFLAGS) $(CXXFLAGS)
CPP_EXAMPLES := $(BUILD)/examples/cpp/liver_drag
CPP_TESTS   := $(BUILD)/tests/cpp/test_hpp
CPP_NOEXC   := $(BUILD)/tests/cpp/test_hpp_noexcept

$(CPP_EXAMPLES): $(BUILD)/examples/cpp/%: examples/cpp/%.cpp $(STATIC)
	@mkdir -p $(dir $@)
	$(CXX) $(CXX_FLAGS_ALL) $(LDSAN) $(LDFLAGS) -o $@ $< $(STATIC) $(LIBS)

$(CPP_TESTS): $(BUILD)/tests/cpp/%: tests/cpp/%.cpp $(STATIC)
	@mkdir -p $(dir $@)
	$(CXX) $(CXX_FLAGS_ALL) $(LDSAN) $(LDFLAGS) -o $@ $< $(STATIC) $(LIBS)

$(CPP_NOEXC): $(BUILD)/tests/cpp/%: tests/cpp/%.cpp $(STATIC)
	@mkdir -p $(dir $@)
	$(CXX) $(CXX_FLAGS_ALL) -fno-exceptions $(LDSAN) $(LDFLAGS) -o $@ $< $(STATIC) $(LIBS)

.PHONY: examples-cpp test-cpp
examples-cpp: $(CPP_EXAMPLES)

test-cpp: $(CPP_EXAMPLES) $(CPP_TESTS) $(CPP_NOEXC)
	FBF_MESHES=$(FBF_MESHES) $(BUILD)/tests/cpp/test_hpp
	$(BUILD)/tests/cpp/test_hpp_noexcept
	$(BUILD)/examples/cpp/liver_drag $(BUILD)/examples/cpp/out $(FBF_MESHES)/liver2.obj
	@for std in c++17 c++20; do \
	    printf '#include <fiberfluid.hpp>\n' | $(CXX) $(CXX_WARN) -std=$$std -Iinclude -fsyntax-only -x c++ - || \
	        { echo "test-cpp: FAILED, include/fiberfluid.hpp does not compile alone as $$std"; exit 1; }; \
	done
	$(CXX) $(CXX_WARN) -DFBF_NO_EXCEPTIONS -Iinclude -fsyntax-only tests/cpp/test_hpp_noexcept.cpp
	@if $(CXX) $(CXX_WARN) -fno-exceptions -DFBF_TEST_USE_THROWING -Iinclude -fsyntax-only \
	        tests/cpp/test_hpp_noexcept.cpp 2>/dev/null; then \
	    echo "test-cpp: FAILED, a throwing form is declared under -fno-exceptions"; exit 1; fi
	@echo "test-cpp: passed (bit-identical to the C API, errors, -fno-exceptions)"

-include $(wildcard $(BUILD)/examples/cpp/*.d $(BUILD)/tests/cpp/*.d)
# --- end of C++ ---

# --- command line (cli/) ---
# make (all) also builds $(CLI_BIN), the program `fiberfluid` (run, check, repair): cli/*.c and
# the SVG writer of the examples (examples/common/svg*.c, compiled here, not copied), public
# headers only, linked with the static library. make test-cli runs tests/cli/run.sh, which
# drives the program and tests/cli/vtk_check (the VTK it wrote against the same case through
# the API). `make test` calls it. CLI_BIN is defined here so that install can pick it up.
CLI_BIN     := $(BUILD)/fiberfluid
CLI_OBJ     := $(patsubst cli/%.c,$(BUILD)/cli/%.o,$(wildcard cli/*.c))
CLI_SVG_OBJ := $(patsubst examples/common/%.c,$(BUILD)/cli/common/%.o,$(wildcard examples/common/svg*.c))
CLI_CHECK   := $(BUILD)/tests/cli/vtk_check
.PHONY: test-cli
all: $(CLI_BIN)

$(CLI_OBJ): $(BUILD)/cli/%.o: cli/%.c
	@mkdir -p $(dir $@)
	$(CC) $(EX_CFLAGS) -Icli -c $< -o $@

$(CLI_SVG_OBJ): $(BUILD)/cli/common/%.o: examples/common/%.c
	@mkdir -p $(dir $@)
	$(CC) $(EX_CFLAGS) -c $< -o $@

$(CLI_BIN): $(CLI_OBJ) $(CLI_SVG_OBJ) $(STATIC)
	$(CC) $(LDSAN) $(LDFLAGS) -o $@ $(CLI_OBJ) $(CLI_SVG_OBJ) $(STATIC) $(LIBS)

$(CLI_CHECK): tests/cli/vtk_check.c $(STATIC)
	@mkdir -p $(dir $@)
	$(CC) $(EX_CFLAGS) $(LDSAN) $(LDFLAGS) -o $@ $< $(STATIC) $(LIBS)

test-cli: $(CLI_BIN) $(CLI_CHECK)
	sh tests/cli/run.sh $(BUILD) $(FBF_MESHES)

-include $(wildcard $(BUILD)/cli/*.d $(BUILD)/cli/common/*.d $(BUILD)/tests/cli/*.d)
# --- end of command line ---

# --- Python package (python/) ---
# make test-python: a virtual environment in $(BUILD)/venv (python3 -m venv; numpy, pytest and trimesh from
# PyPI), the package installed into it from ./python (its build hook runs make BUILD=$(BUILD) lib
# and bundles $(BUILD)/libfiberfluid.so in the package), then pytest on python/tests (which
# builds a C reference driver against include/ and the library, so it needs the compiler).
# make test runs it last when BUILD is the default build/, SANITIZE=0 and SUITESPARSE=1: python
# cannot load a sanitizer build. PYTHON: the interpreter the venv is made from.
PYTHON       ?= python3
PY_VENV      := $(abspath $(BUILD)/venv)
PYTHON_TESTS := $(if $(and $(filter build,$(BUILD)),$(filter 0,$(SANITIZE)),$(filter 1,$(SUITESPARSE))),1)
.PHONY: test-python
test-python: $(BUILD)/libfiberfluid.so
	@test -x $(PY_VENV)/bin/python || $(PYTHON) -m venv $(PY_VENV)
	$(PY_VENV)/bin/python -m pip install -q --disable-pip-version-check numpy pytest trimesh
	FIBERFLUID_BUILD=$(BUILD) $(PY_VENV)/bin/python -m pip install -q --disable-pip-version-check \
	    --force-reinstall --no-deps ./python
	cd python && env -u FIBERFLUID_LIBRARY FIBERFLUID_REPO=$(CURDIR) FBF_MESHES=$(FBF_MESHES) \
	    $(PY_VENV)/bin/python -m pytest -q -p no:cacheprovider tests
# --- end of Python package ---

# The package's own copies (python/setup.py runs make python-pkg and copies them into the
# package): $(BUILD)/pkg/libfiberfluid.so, the same objects as the library with the soname
# libfiberfluid.so (the name it has inside the package), and $(BUILD)/pkg/fiberfluid, the
# command line linked against that library with the run path $$ORIGIN/.. (the program sits in
# fiberfluid/bin/, the library in fiberfluid/). make wheel: scripts/wheel.sh, a manylinux wheel
# (pip wheel + auditwheel repair) in $(BUILD)/wheel/.
PKG_DIR      := $(BUILD)/pkg
.PHONY: python-pkg wheel
python-pkg: $(PKG_DIR)/libfiberfluid.so $(PKG_DIR)/fiberfluid

$(PKG_DIR)/libfiberfluid.so: $(OBJ)
	@mkdir -p $(dir $@)
	$(CC) -shared -Wl,-soname,libfiberfluid.so $(LDSAN) $(LDFLAGS) -o $@ $^ $(LIBS)

$(PKG_DIR)/fiberfluid: $(CLI_OBJ) $(CLI_SVG_OBJ) $(PKG_DIR)/libfiberfluid.so
	$(CC) $(LDSAN) $(LDFLAGS) -o $@ $(CLI_OBJ) $(CLI_SVG_OBJ) $(PKG_DIR)/libfiberfluid.so -lm \
	    -Wl,-rpath,'$$ORIGIN/..'

wheel:
	sh scripts/wheel.sh $(BUILD)/wheel

# --- bit-for-bit regression harness (tests/bitwise/) ---
# make bitwise              builds $(BITWISE_BIN) (tests/bitwise/bitwise.c, public header only,
#                           against the static library) and runs it into $(BUILD)/bitwise/now.txt:
#                           every case's results as hex floats, for diff.
# make bitwise-base REV=r   scripts/bitwise.sh r: the same harness against revision r's library
#                           (a temporary git worktree), compared with this tree's output;
#                           "bitwise: N cases identical" or the first differing lines (exit 1).
# BITWISE_SRC, BITWISE_INC and BITWISE_LIB let the script build the harness with these flags
# against another tree's header and library (it calls the bitwise-bin target).
BITWISE_SRC ?= tests/bitwise/bitwise.c
BITWISE_INC ?= include
BITWISE_LIB ?= $(STATIC)
BITWISE_BIN ?= $(BUILD)/bitwise/fbf-bitwise
BITWISE_ENV := FBF_MESHES=$(FBF_MESHES) OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
.PHONY: bitwise bitwise-bin bitwise-base
$(BITWISE_BIN): $(BITWISE_SRC) $(BITWISE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(WARN) $(OPT) $(GCC_FIX) -I$(BITWISE_INC) $(CFLAGS) $(LDSAN) $(LDFLAGS) -o $@ \
	    $(BITWISE_SRC) $(BITWISE_LIB) $(LIBS)

bitwise-bin: $(BITWISE_BIN)

bitwise: $(BITWISE_BIN)
	$(BITWISE_ENV) $(BITWISE_BIN) > $(BUILD)/bitwise/now.txt
	@echo "bitwise: $$(grep -c '^=== case ' $(BUILD)/bitwise/now.txt) cases in $(BUILD)/bitwise/now.txt"

bitwise-base:
	@test -n "$(REV)" || { echo "usage: make bitwise-base REV=<git revision>"; exit 2; }
	sh scripts/bitwise.sh $(REV)
# --- end of bit-for-bit regression harness ---
# --- coverage ---
# make coverage  the Check suite built with gcc's --coverage (gcov) in build/coverage/, run once,
#                then gcovr's line and branch figures for src/ (the per-file table in
#                build/coverage/coverage.txt). The .gcda files of an earlier run are removed
#                first: the figures are of this run alone. deps-coverage installs gcovr
#                (scripts/deps.sh --coverage) when it is missing.
# COVERAGE_OPT: -O2 as the normal build (the run takes some 4 minutes here; at -O0, 9);
# -fprofile-update=atomic because the embed suite steps bodies in two threads at once (plain
# counters race, and gcovr refuses the negative counts that result). -Wno-maybe-uninitialized:
# with the instrumentation GCC 12 warns a false one in src/mesh_obj.c (as it does at -O1 and
# under ThreadSanitizer, see tsan above); the normal build keeps the warning.
COVERAGE_BUILD ?= build/coverage$(if $(NOSPARSE),-$(NOSPARSE))
COVERAGE_OPT   ?= -O2 -fprofile-update=atomic
.PHONY: coverage deps-coverage
deps-coverage:
	@command -v gcovr >/dev/null 2>&1 || { echo "missing: gcovr"; sh scripts/deps.sh --coverage; }

coverage: deps deps-coverage
	@$(MAKE) --no-print-directory BUILD=$(COVERAGE_BUILD) SANITIZE=0 \
	    CFLAGS='--coverage $(COVERAGE_OPT) -DFBF_TEST_COVERAGE -Wno-maybe-uninitialized $(CFLAGS)' \
	    LDFLAGS='--coverage $(LDFLAGS)' $(COVERAGE_BUILD)/tests/fbf-tests
	find $(COVERAGE_BUILD) -name '*.gcda' -delete
	FBF_MESHES=$(FBF_MESHES) $(COVERAGE_BUILD)/tests/fbf-tests
	gcovr --root . --filter 'src/' --print-summary -o $(COVERAGE_BUILD)/coverage.txt $(COVERAGE_BUILD)
	@echo "coverage: the per-file table is in $(COVERAGE_BUILD)/coverage.txt"
# --- end of coverage ---

# --- documentation (docs/) ---
# make docs        docs/reference/c.md from the public headers' comments (scripts/c_reference.py:
#                  a public name without a comment fails it) and the Python reference from
#                  python/src's docstrings: pdoc's pages in $(BUILD)/docs/python/ (under python
#                  -W error: a pdoc warning fails it) and docs/reference/python.md
#                  (scripts/py_reference.py), after scripts/py_docstrings.py (a public name
#                  without a docstring fails it). pdoc is pip-installed into $(BUILD)/venv.
# make docs-check  what CI runs: the same, except that docs/reference/c.md and python.md must
#                  already be what the sources give (else: run make docs, commit them); then tests/docs/run.sh
#                  (the generators fail on an undocumented name, the snippet runner on a broken
#                  snippet) and the README's snippets as pasted (scripts/readme_snippets.sh,
#                  against $(BUILD)'s static library and the venv make test-python made), the
#                  tutorial's C program, and every relative link and picture of README.md and
#                  docs/ (scripts/doc_links.py: the file, and the heading or anchor of a #fragment).
DOC_HEADERS := include/fiberfluid.h include/fiberfluid/paper.h
DOC_C_REF   := docs/reference/c.md
DOC_PY_REF  := docs/reference/python.md
.PHONY: docs docs-check docs-python
docs:
	python3 scripts/c_reference.py $(DOC_HEADERS) -o $(DOC_C_REF)
	@$(MAKE) --no-print-directory docs-python

docs-python:
	@test -x $(PY_VENV)/bin/python || $(PYTHON) -m venv $(PY_VENV)
	@$(PY_VENV)/bin/python -c 'import pdoc, numpy' 2>/dev/null || \
	    $(PY_VENV)/bin/python -m pip install -q --disable-pip-version-check pdoc numpy
	PYTHONPATH=$(CURDIR)/python/src $(PY_VENV)/bin/python scripts/py_docstrings.py fiberfluid
	PYTHONPATH=$(CURDIR)/python/src $(PY_VENV)/bin/python -W error -m pdoc fiberfluid \
	    -o $(BUILD)/docs/python
	@echo "docs: the Python reference in $(BUILD)/docs/python/index.html"
	PYTHONPATH=$(CURDIR)/python/src $(PY_VENV)/bin/python scripts/py_reference.py \
	    $(if $(DOC_CHECK),--check) -o $(DOC_PY_REF)

docs-check: $(STATIC)
	python3 scripts/c_reference.py --check $(DOC_HEADERS) -o $(DOC_C_REF)
	@$(MAKE) --no-print-directory DOC_CHECK=1 docs-python
	PYTHON=$(PY_VENV)/bin/python sh tests/docs/run.sh $(BUILD)
	PYTHON=$(PY_VENV)/bin/python FBF_LIBS='$(LIBS)' sh scripts/readme_snippets.sh README.md $(BUILD)
	WANT=c FBF_LIBS='$(LIBS)' sh scripts/readme_snippets.sh docs/tutorial.md $(BUILD)
	python3 scripts/doc_links.py
# --- end of documentation ---
