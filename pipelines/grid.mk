# The paper's experiment grid: detectors x features x K x classifiers, plus the
# global features with every classifier. Every detect/describe result is shared
# by all K and both classifiers; safe under make -j.
GRID_DETS ?= narf harris3d us
GRID_FEATS ?= narf shot shotcolor pfhrgb fpfh
GRID_DICTS ?= 25 50 100 200
$(foreach k,$(GRID_DICTS),$(call semloc_decimal,$(k),GRID_DICTS))
GRID_CLS ?= svm knn
GRID_GLOBAL ?= esf
GRID_OUT ?= $(WORK)/grid/$(DATANAME)

ifneq ($(filter grid grid-runs $(GRID_OUT)/results.csv,$(MAKECMDGOALS)),)
GRID_REPORTS := $(foreach d,$(GRID_DETS),$(foreach f,$(GRID_FEATS),$(foreach k,$(GRID_DICTS),$(foreach c,$(GRID_CLS),\
  $(eval $(call semloc_run,$(d),$(f),$(k),$(c)))$(call report_dir,$(d),$(f),$(k),$(c))/report.json)))) \
  $(foreach f,$(GRID_GLOBAL),$(foreach c,$(GRID_CLS),\
  $(eval $(call semloc_run,none,$(f),0,$(c)))$(call report_dir,none,$(f),0,$(c))/report.json))
endif

# A run that cannot be computed (say, fewer descriptors than K) does not stop
# the grid: the other runs go on (make -k), the table and the figure are made
# from the reports that exist, results.md lists the missing ones, and grid
# exits non-zero so a script notices.
.PHONY: grid grid-runs
grid:
	@$(MAKE) --no-print-directory -f $(firstword $(MAKEFILE_LIST)) -k grid-runs; status=$$?; \
	  $(MAKE) --no-print-directory -f $(firstword $(MAKEFILE_LIST)) $(GRID_OUT)/results.csv || exit 1; \
	  cat $(GRID_OUT)/results.md; \
	  echo "grid: $(GRID_OUT)/results.md, results.csv, fig5.svg"; \
	  if [ $$status -ne 0 ]; then echo "grid: some runs failed (listed at the top of results.md)" >&2; exit $$status; fi

grid-runs: $(GRID_REPORTS)

$(GRID_OUT)/results.csv: $(wildcard $(GRID_REPORTS)) | $(BUILD_STAMP)
	$(BIN)/grid-report --missing-ok --out-dir $(GRID_OUT) $(GRID_REPORTS)
