# The paper's experiment grid: detectors x features x K x classifiers, plus the
# global features with every classifier. Every detect/describe result is shared
# by all K and both classifiers; safe under make -j.
# GRID_DETS GRID_FEATS GRID_DICTS GRID_CLS GRID_SMOOTH GRID_GLOBAL: declared
# with the pipeline's dimensions (pipelines/declared.mk), as are the cells.
GRID_OUT ?= $(WORK)/grid/$(DATANAME)
$(call semloc_check_path,GRID_OUT,$(GRID_OUT))

ifneq ($(filter grid grid-runs $(GRID_OUT)/results.csv,$(MAKECMDGOALS)),)
GRID_REPORTS := $(semloc_grid_reports)
endif

# A run that cannot be computed does not stop the grid: the other runs go on
# (make -k), and the table and the figure are made from the reports that exist.
# A stage that fails because the data cannot support the computation (say,
# fewer descriptors than K) exits 3 and leaves <its output>.gap holding the
# cause: such a cell is a gap, a result ("— (132 descriptors < K = 200)" in
# results.md, the `gap` column of results.csv), and grid exits 0. A missing
# report without a .gap in its folders is a failure: results.md lists it at
# the top, and grid exits non-zero.
GRID_REPORT_CMD = $(BIN)/grid-report --gaps --runs-dir $(RUNS) --out-dir $(GRID_OUT) $(GRID_REPORTS)
.PHONY: grid grid-runs
# One shell line (it runs the recursive makes, so it also runs under make -n,
# which then prints the grid-report command instead of running it).
grid:
	@$(MAKE) --no-print-directory -f $(SEMLOC_MAKEFILE) SEMLOC_LOCKED=1 -k grid-runs; status=$$?; \
	  $(if $(SEMLOC_QUESTION),exit $$status;)$(if $(SEMLOC_DRY),echo '$(GRID_REPORT_CMD)'; exit $$status;) \
	  $(GRID_REPORT_CMD); report=$$?; \
	  [ -f $(GRID_OUT)/results.md ] && cat $(GRID_OUT)/results.md; \
	  echo "grid: $(GRID_OUT)/results.md, results.csv, fig5.svg (and fig5-encodings.svg when the grid has other encodings), index.html (the grid as one page)"; \
	  case $$report in \
	    0) if [ $$status -ne 0 ]; then echo "grid: a stage failed although every report exists (see the log above)" >&2; exit $$status; fi ;; \
	    3) echo "grid: every run that could not be computed is a gap (its cause is in results.md and results.csv)" ;; \
	    *) echo "grid: some runs failed without a gap (listed at the top of results.md and above)" >&2; exit 1 ;; \
	  esac

grid-runs: $(GRID_REPORTS)

# The tables alone (no exit status for failed runs: grid gives that).
$(GRID_OUT)/results.csv: $(wildcard $(GRID_REPORTS)) semloc-force | $(BUILD_STAMP)
	$(BIN)/grid-report --missing-ok --runs-dir $(RUNS) --out-dir $(GRID_OUT) $(GRID_REPORTS)
.PHONY: semloc-force
semloc-force:
