# The dataset: a manifest given as DATA, or the demo building made by synth.
DEMO_DIR := $(WORK)/demo
DEMO_OPTS ?= --width 160 --height 120 --frames 80 --seed 7

ifeq ($(strip $(DATA)),)
  DATA := $(DEMO_DIR)/manifest.json
  DATANAME := demo
  $(DATA): | $(BUILD_STAMP)
	$(BIN)/synth --out $(DEMO_DIR) $(DEMO_OPTS)
else
  # <folder>-<file> of the manifest names its results
  DATANAME := $(notdir $(patsubst %/,%,$(dir $(abspath $(DATA)))))-$(basename $(notdir $(DATA)))
endif

RUNS := $(WORK)/runs/$(DATANAME)

# Cloud lists of the manifest's sequences (SEMLOC_CLOUDS_<seq>): a changed cloud
# reruns detect (and describe) for its sequence.
CLOUD_DEPS := $(RUNS)/clouds.mk
ifeq ($(filter help clean-runs clean-demo,$(MAKECMDGOALS)),)
  -include $(CLOUD_DEPS)
endif
$(CLOUD_DEPS): $(DATA) | $(BUILD_STAMP)
	$(BIN)/semloc-clouds --manifest $(DATA) --out $@
