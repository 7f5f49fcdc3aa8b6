# The executables are a prerequisite of every stage (order-only: rebuilding the
# code does not by itself invalidate results; `make clean-runs` does).
# install-deps runs first, so a fresh Debian machine needs nothing else.
SEMLOC_SOURCES := $(shell find $(SEMLOC_ROOT)/core $(SEMLOC_ROOT)/stages $(SEMLOC_ROOT)/tools \
  $(SEMLOC_ROOT)/CMakeLists.txt \( -name '*.cpp' -o -name '*.hpp' -o -name CMakeLists.txt \) 2>/dev/null)
# SEMLOC_BUILD=0: use the executables in $(BUILD) as they are (the tests do).
SEMLOC_BUILD ?= 1
BUILD_STAMP := $(if $(filter 0,$(SEMLOC_BUILD)),,$(BUILD)/.semloc-built)
ifneq ($(BUILD_STAMP),)

$(BUILD_STAMP): $(SEMLOC_SOURCES)
	$(SEMLOC_ROOT)/tools/install-deps
	cmake -S $(SEMLOC_ROOT) -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > $(BUILD)-configure.log 2>&1 || { cat $(BUILD)-configure.log; exit 1; }
	cmake --build $(BUILD) -j$$(nproc) --target semloc_stages semloc_tools
	@touch $@
endif
