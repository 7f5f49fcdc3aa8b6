# The dataset: a manifest given as DATA, or the demo building made by synth.
DEMO_DIR := $(WORK)/demo
DEMO_OPTS ?= --width 200 --height 150 --frames 80 --seed 7

# goals that read no dataset
SEMLOC_NO_DATA := $(if $(MAKECMDGOALS),$(if $(filter-out help clean-demo,$(MAKECMDGOALS)),,1))

ifeq ($(strip $(DATA)),)
  DATA := $(DEMO_DIR)/manifest.json
  DATANAME ?= demo
  $(DATA): | $(BUILD_STAMP)
	$(BIN)/synth --out $(DEMO_DIR) $(DEMO_OPTS)
else ifeq ($(DATANAME),)
  # The run folder is named after the manifest's "name" (default: its folder's
  # name), sanitized to [A-Za-z0-9._-]. semloc-clouds reads it into a fragment
  # kept per manifest path; Make builds the executables, remakes the fragment
  # and restarts, and the pipeline is defined on the second reading.
  SEMLOC_NAME_MK := $(WORK)/manifests/$(firstword $(shell printf '%s' $(call semloc_q,$(abspath $(DATA))) | md5sum)).mk
  ifeq ($(SEMLOC_NO_DATA),)
    include $(SEMLOC_NAME_MK)
  endif
  $(SEMLOC_NAME_MK): $(DATA) | $(BUILD_STAMP)
	$(BIN)/semloc-clouds --manifest $(DATA) --name-mk $@
  DATANAME := $(SEMLOC_DATANAME)
  # not read yet: define no run (and write no stamp) on this reading
  SEMLOC_NAME_PENDING := $(if $(DATANAME),,1)
endif

RUNS := $(WORK)/runs/$(DATANAME)

# One manifest per run folder: $(RUNS)/manifest.path records the manifest's
# absolute path; another manifest with the same name is an error.
SEMLOC_MANIFEST_ABS := $(abspath $(DATA))
ifeq ($(SEMLOC_NAME_PENDING)$(SEMLOC_NO_DATA),)
  SEMLOC_CLAIM := $(shell cat $(call semloc_q,$(RUNS)/manifest.path) 2>/dev/null)
  ifeq ($(SEMLOC_CLAIM),)
    # claimed on first use (not by a dry run, nor by clean-runs)
    ifeq ($(SEMLOC_DRY)$(if $(MAKECMDGOALS),$(if $(filter-out clean-runs,$(MAKECMDGOALS)),,1)),)
      $(shell mkdir -p $(call semloc_q,$(RUNS)) && printf '%s\n' $(call semloc_q,$(SEMLOC_MANIFEST_ABS)) > $(call semloc_q,$(RUNS)/manifest.path))
    endif
  else ifneq ($(SEMLOC_CLAIM),$(SEMLOC_MANIFEST_ABS))
    $(error $(RUNS) holds the results of $(SEMLOC_CLAIM), not of $(SEMLOC_MANIFEST_ABS) (both are named '$(DATANAME)'): give this manifest its own "name", or run with DATANAME=another-name)
  endif
endif

# Cloud lists of the manifest's sequences (SEMLOC_CLOUDS_<seq>): a changed cloud
# reruns detect (and describe) for its sequence.
CLOUD_DEPS := $(RUNS)/clouds.mk
ifeq ($(filter help clean-runs clean-demo,$(MAKECMDGOALS))$(SEMLOC_NAME_PENDING),)
  -include $(CLOUD_DEPS)
endif
$(CLOUD_DEPS): $(DATA) | $(BUILD_STAMP)
	$(BIN)/semloc-clouds --manifest $(DATA) --out $@
