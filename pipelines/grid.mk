# The paper's experiment grid: detectors x features x K x classifiers, plus the
# global features with every classifier. Every detect/describe result is shared
# by all K and both classifiers; safe under make -j.
GRID_DETS ?= narf harris3d us
GRID_FEATS ?= narf shot shotcolor pfhrgb fpfh
GRID_DICTS ?= 25 50 100 200
GRID_CLS ?= svm knn
GRID_GLOBAL ?= esf
GRID_OUT ?= $(WORK)/grid/$(DATANAME)

ifneq ($(filter grid,$(MAKECMDGOALS)),)
GRID_REPORTS := $(foreach d,$(GRID_DETS),$(foreach f,$(GRID_FEATS),$(foreach k,$(GRID_DICTS),$(foreach c,$(GRID_CLS),\
  $(eval $(call semloc_run,$(d),$(f),$(k),$(c)))$(call report_dir,$(d),$(f),$(k),$(c))/report.json)))) \
  $(foreach f,$(GRID_GLOBAL),$(foreach c,$(GRID_CLS),\
  $(eval $(call semloc_run,none,$(f),0,$(c)))$(call report_dir,none,$(f),0,$(c))/report.json))
endif

.PHONY: grid
grid: $(GRID_OUT)/results.csv
	@cat $(GRID_OUT)/results.md
	@echo "grid: $(GRID_OUT)/results.md, results.csv, fig5.svg"

$(GRID_OUT)/results.csv: $(GRID_REPORTS) | $(BUILD_STAMP)
	$(BIN)/grid-report --out-dir $(GRID_OUT) $(GRID_REPORTS)
