# fiberfluid: plain GNU Makefile.
#   make                 build/libfiberfluid.a and build/libfiberfluid.so (soname libfiberfluid.so.0.2)
#   make test            build and run the Check suites (installs the dependencies that are missing)
#   make test SANITIZE=1 the same under AddressSanitizer + UndefinedBehaviorSanitizer (build/san/)
#   make examples demo bench install PREFIX=...
#   make SUITESPARSE=0   build without SuiteSparse (build/nosparse/, build/san-nosparse/)

PREFIX     ?= /usr/local
CC         ?= cc
SANITIZE   ?= 0
SUITESPARSE ?= 1

# The version has one source, include/fiberfluid.h. While the major version is 0 the soname
# carries major.minor (a minor version may break the ABI), from 1 on the major version alone.
version_of = $(shell sed -n 's/^[#]define FBF_VERSION_$(1) *\([0-9][0-9]*\).*/\1/p' include/fiberfluid.h)
VMAJOR     := $(call version_of,MAJOR)
VMINOR     := $(call version_of,MINOR)
VERSION    := $(VMAJOR).$(VMINOR).$(call version_of,PATCH)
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
LIBS       := $(strip $(SPARSE_LIB) -lm)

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

.PHONY: all lib test check examples demo bench deps deps-bench install clean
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
	    printf '\043include <%s>\n' "$$h" | $(CC) $(SPARSE_DEF) -E -x c - >/dev/null 2>&1 || \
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
test check: deps
	@$(MAKE) --no-print-directory $(TEST_BIN) $(BUILD)/libfiberfluid.so
	FBF_MESHES=$(FBF_MESHES) $(TEST_BIN)
	FBF_LIBS='$(LIBS)' sh tests/embedding.sh $(BUILD)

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

$(BUILD)/fiberfluid.pc: Makefile
	@mkdir -p $(dir $@)
	printf 'prefix=%s\nlibdir=$${prefix}/lib\nincludedir=$${prefix}/include\n\nName: fiberfluid\nDescription: soft tissue as elastic fibers filled with fluid (Costa method)\nVersion: %s\nLibs: -L$${libdir} -lfiberfluid\nLibs.private: %s\nCflags: -I$${includedir}\n' \
	    '$(PREFIX)' '$(VERSION)' '$(LIBS)' > $@

install: lib $(BUILD)/fiberfluid.pc
	install -d $(DESTDIR)$(PREFIX)/include/fiberfluid $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 644 include/fiberfluid.h $(DESTDIR)$(PREFIX)/include/
	install -m 644 include/fiberfluid/*.h $(DESTDIR)$(PREFIX)/include/fiberfluid/
	install -m 644 $(STATIC) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(SHARED) $(DESTDIR)$(PREFIX)/lib/
	ln -sf libfiberfluid.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libfiberfluid.so.$(SOMAJOR)
	ln -sf libfiberfluid.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libfiberfluid.so
	install -m 644 $(BUILD)/fiberfluid.pc $(DESTDIR)$(PREFIX)/lib/pkgconfig/

clean:
	rm -rf build

# The header dependencies that -MMD wrote (none before the first build).
-include $(wildcard $(BUILD)/obj/*.d $(BUILD)/tests/*.d $(BUILD)/examples/*.d \
                    $(BUILD)/examples/common/*.d $(BUILD)/bench/*.d)
