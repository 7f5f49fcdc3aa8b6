## semloc Makefile.pipeline: variables (name = default)
##
##   DATA = (demo)     dataset manifest (JSON, see docs/manifest.md); empty = the
##                     demo building, generated on first use into $(WORK)/demo
##   TRAIN_SEQ = train sequence the dictionary and the classifier learn from
##   TEST_SEQ = test   sequence that is classified and scored
##   DET = us          keypoint detector: us | harris3d | narf
##   FEAT = fpfh       feature: fpfh | pfh | pfhrgb | shot | shotcolor | narf (local), esf (global)
##   DICT = 50         dictionary size K
##   CLS = svm         classifier: svm | knn
##   WORK = work       folder of all outputs (runs/<data>/<det>/<feat>/...)
##   THREADS = 0       worker threads per stage (0 = all cores); never changes an output
##   SEED = 1          seed of k-means and of the classifier's cross-validation folds
##   BUILD = <repo>/build   CMake build folder of the executables
##
##   Extra options, tracked by stamp files (changing them reruns what depends on them):
##   DETECT_OPTS       e.g. "--param radius=0.05"      (all detectors)
##   DETECT_OPTS_<det> e.g. DETECT_OPTS_harris3d="--param radius=0.04"
##   DESCRIBE_OPTS, DESCRIBE_OPTS_<feat>  e.g. "--param radius=0.05 --normal-param normal_smoothing=5"
##   CLUSTER_OPTS      e.g. "--max-iterations 50 --max-samples 50000"
##   TRAIN_OPTS, TRAIN_OPTS_<cls>   e.g. TRAIN_OPTS_knn="--param k=5"
##   DEMO_OPTS         options of tools' synth for the demo building
##
##   Grid (make -f Makefile.pipeline grid):
##   GRID_DETS = narf harris3d us
##   GRID_FEATS = narf shot shotcolor pfhrgb fpfh
##   GRID_DICTS = 25 50 100 200
##   GRID_CLS = svm knn
##   GRID_GLOBAL = esf   global features run with every classifier (empty = none)
##   GRID_OUT = $(WORK)/grid/<data>   results.csv, results.md, fig5.svg
##
## Targets: all (default: one run, prints its report), grid, help, clean-runs, clean-demo.
## Every command Make runs is printed: copy one to rerun a stage by hand.

DATA ?=
TRAIN_SEQ ?= train
TEST_SEQ ?= test
DET ?= us
FEAT ?= fpfh
DICT ?= 50
CLS ?= svm
WORK ?= work
THREADS ?= 0
SEED ?= 1
BUILD ?= $(SEMLOC_ROOT)/build
BIN := $(BUILD)/bin

# Features that describe a whole frame: no detect/cluster/encode.
GLOBAL_FEATURES := esf

# Sizes and counts that reach a path must be plain decimals: the stages read
# integers as decimals only, and DICT=050 must not name a run "k050" that is K=50
# (or, with CLI11's base-0 reading, K=40).
semloc_decimal = $(if $(shell printf '%s' '$(1)' | grep -Ex '[1-9][0-9]*'),,$(error $(2)=$(1): expected a positive decimal integer without leading zeros))
$(call semloc_decimal,$(DICT),DICT)
$(if $(filter-out 0,$(THREADS)),$(call semloc_decimal,$(THREADS),THREADS))
