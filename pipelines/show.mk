# The `show` goal: one frame of the run the variables name, drawn by the show
# stage from the run's artifacts (Make builds those that are missing):
#   make -f Makefile.pipeline show FRAME=<id> [SEQ=<sequence>]
# writes <predictions' folder>/show-<SEQ>/<id>.png and .ply: the classifier's
# folder, or its smooth-<m>/ folder with SMOOTH. The bars are the run's
# predictions of TEST_SEQ (smoothed with SMOOTH); the pipeline classifies no
# other sequence, so a frame of another SEQ is drawn without bars.
SEQ ?= $(TEST_SEQ)

.PHONY: show
ifneq ($(filter show,$(MAKECMDGOALS)),)
ifeq ($(SEMLOC_NAME_PENDING)$(SEMLOC_DECL_PENDING),)
  ifeq ($(strip $(FRAME)),)
    $(error show: give FRAME=<frame id> (an id of sequence $(SEQ) in $(DATA)))
  endif
  ifneq ($(words $(FEAT)),1)
    $(error show: FEAT must be one feature)
  endif
  ifneq ($(or $(findstring +,$(FEAT)),$(call semloc_is_global,$(FEAT))),)
    $(error show: FEAT=$(FEAT) has no keypoints of one local feature to draw (a global or fused feature); \
      draw a live frame with $(BIN)/show --model MODEL --cloud FRAME.pcd --out-dir DIR)
  endif
  SHOW_KEYPOINTS := $(call semloc_path_keypoints,$(DET),$(FEAT),$(DICT),$(ENC),$(PYR),$(CLS),$(SMOOTH),$(SEQ))
  SHOW_DESCRIPTORS := $(call semloc_path_descriptors,$(DET),$(FEAT),$(DICT),$(ENC),$(PYR),$(CLS),$(SMOOTH),$(SEQ))
  SHOW_DICTIONARY := $(call semloc_path_dictionary,$(DET),$(FEAT),$(DICT),$(ENC),$(PYR),$(CLS),$(SMOOTH),$(SEQ))
  SHOW_RUN_PREDICTIONS := $(if $(filter-out none,$(SMOOTH)),$(call semloc_path_smoothed,$(DET),$(FEAT),$(DICT),$(ENC),$(PYR),$(CLS),$(SMOOTH),$(TEST_SEQ)),$(call semloc_path_predictions,$(DET),$(FEAT),$(DICT),$(ENC),$(PYR),$(CLS),$(SMOOTH),$(TEST_SEQ)))
  SHOW_PREDICTIONS := $(if $(filter $(TEST_SEQ),$(SEQ)),$(SHOW_RUN_PREDICTIONS))
  SHOW_DIR := $(patsubst %/,%,$(dir $(SHOW_RUN_PREDICTIONS)))/show-$(SEQ)
  SHOW_STEM := $(shell printf '%s' $(call semloc_q,$(FRAME)) | LC_ALL=C sed 's/[^A-Za-z0-9._-]/_/g')
  SHOW_PNG := $(SHOW_DIR)/$(SHOW_STEM).png

show: $(SHOW_PNG)
	@echo "show: $(SHOW_PNG) and $(SHOW_DIR)/$(SHOW_STEM).ply"

# The PLY is written before the PNG, so the PNG's date stands for both.
$(SHOW_PNG): $(SHOW_KEYPOINTS) $(SHOW_DESCRIPTORS) $(SHOW_DICTIONARY) $(SHOW_PREDICTIONS) $(DATA) | $(BUILD_STAMP)
	$(BIN)/show --threads $(THREADS) --manifest $(DATA) --sequence $(SEQ) --frame $(call semloc_q,$(FRAME)) \
	  --keypoints $(SHOW_KEYPOINTS) --descriptors $(SHOW_DESCRIPTORS) --dictionary $(SHOW_DICTIONARY) \
	  $(if $(SHOW_PREDICTIONS),--predictions $(SHOW_PREDICTIONS)) --out-dir $(SHOW_DIR)
endif
endif
