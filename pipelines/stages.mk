# One rule per artifact, generated per (detector, feature, K, classifier) by
# $(call semloc_run,DET,FEAT,K,CLS); each artifact's rule is defined once, so
# runs and the grid share every detect/describe/cluster result.

comma := ,
is_global = $(filter $(1),$(GLOBAL_FEATURES))

# ---- paths (the parameters an artifact depends on are in its path)
det_dir = $(RUNS)/$(1)
feat_dir = $(if $(call is_global,$(2)),$(RUNS)/global/$(2),$(RUNS)/$(1)/$(2))
keypoints = $(call det_dir,$(1))/keypoints-$(2).h5
descriptors = $(call feat_dir,$(1),$(2))/descriptors-$(3).h5
dict_dir = $(call feat_dir,$(1),$(2))/dict-$(TRAIN_SEQ)-k$(3)
# the features a classifier reads: BoW histograms, or the global descriptors
fit_dir = $(if $(call is_global,$(2)),$(call feat_dir,$(1),$(2))/fit-$(TRAIN_SEQ),$(call dict_dir,$(1),$(2),$(3)))
histograms = $(if $(call is_global,$(2)),$(call feat_dir,$(1),$(2))/histograms-$(4).h5,$(call dict_dir,$(1),$(2),$(3))/histograms-$(4).h5)
cls_dir = $(call fit_dir,$(1),$(2),$(3))/$(4)
# smoothed predictions (method $(5): hmm | window) and their report; none = the classifier's own
smooth_dir = $(call cls_dir,$(1),$(2),$(3),$(4))/smooth-$(5)
report_dir = $(call cls_dir,$(1),$(2),$(3),$(4))$(if $(filter-out none,$(5)),/smooth-$(5))/report-$(TEST_SEQ)
run_info = '{"detector":"$(if $(call is_global,$(2)),none,$(1))"$(comma)"feature":"$(2)"$(comma)"k":$(if $(call is_global,$(2)),0,$(3))$(comma)"classifier":"$(4)"$(comma)"smooth":"$(or $(5),none)"$(comma)"train":"$(TRAIN_SEQ)"$(comma)"test":"$(TEST_SEQ)"}'

# ---- stamps: "write if different", evaluated when the makefile is read
# (semloc_q, SEMLOC_DRY: pipelines/config.mk). Paths are quoted for the shell,
# although config.mk already refuses paths with whitespace or shell characters.
# Under make -n / -q nothing is written: a stamp whose content would change
# is made to look out of date instead, so the dry run lists what would rerun.
.PHONY: semloc-stale-stamp
semloc-stale-stamp: ;
define write_stamp
$(if $(SEMLOC_DRY),\
  $(if $(SEMLOC_STALE_$(1)),,$(if $(shell printf '%s\n' $(call semloc_q,$(2)) | cmp -s - $(call semloc_q,$(1)) 2>/dev/null || echo stale),$(eval SEMLOC_STALE_$(1) := 1)$(eval $(1): semloc-stale-stamp ; @:))),\
  $(shell mkdir -p $(call semloc_q,$(dir $(1))) && printf '%s\n' $(call semloc_q,$(2)) > $(call semloc_q,$(1).new) && \
    { cmp -s $(call semloc_q,$(1).new) $(call semloc_q,$(1)) || mv -f $(call semloc_q,$(1).new) $(call semloc_q,$(1)); }; rm -f $(call semloc_q,$(1).new)))
endef

# ---- how a stage command runs: $(call STAGE,name) is "$(RUN) $(BIN)/name
# --threads $(THREADS)", with STAGE_NAME set to the stage's name while RUN is
# expanded, so that a job prefix can ask per stage (RUN='$(SRUN)' below; see
# docs/cluster.md). Every stage recipe goes through it.
STAGE_RUN = $(foreach STAGE_NAME,$(1),$(RUN))
STAGE = $(call STAGE_RUN,$(1)) $(BIN)/$(1) --threads $(THREADS)
STAGE_NOTHREADS = $(call STAGE_RUN,$(1)) $(BIN)/$(1)

# ---- frame shards (SHARDS=n): detect, describe and encode of one sequence as n jobs
# on contiguous frame ranges (--shard i/n), joined by merge into the file the
# unsharded stage writes. Shards are kept where they are made
# (<artifact folder>/shards/) until the merge succeeded, so that a rerun after
# an interruption computes only the missing ones; merge then removes them
# (KEEP_SHARDS=1 keeps them). They are .SECONDARY: once merged, their absence
# does not make the artifact stale.
shard_ids := $(if $(filter-out 1,$(SHARDS)),$(shell seq 0 $$(( $(SHARDS) - 1 ))))
shard_path = $(dir $(1))shards/$(basename $(notdir $(1))).$(2)of$(SHARDS).h5
shard_paths = $(foreach i,$(shard_ids),$(call shard_path,$(1),$(i)))

# $(call sharded_rule,target,prerequisites,stage,command options): the rule of
# a per-frame artifact, whole or in shards
sharded_rule = $(if $(shard_ids),$(call sharded_rule_n,$(1),$(2),$(3),$(4)),$(call sharded_rule_1,$(1),$(2),$(3),$(4)))
define sharded_rule_1
$(1): $(2) | $(BUILD_STAMP)
	$(call STAGE,$(3)) $(4) --out $$@
endef
define sharded_rule_n
$(1): $(call shard_paths,$(1)) | $(BUILD_STAMP)
	$(call STAGE,merge) --out $$@ $$^$(if $(filter-out 0,$(KEEP_SHARDS)),, && rm -f $$^)
.SECONDARY: $(call shard_paths,$(1))
$(foreach i,$(shard_ids),$(call sharded_rule_shard,$(1),$(2),$(3),$(4),$(i)))
endef
define sharded_rule_shard
$(call shard_path,$(1),$(5)): $(2) | $(BUILD_STAMP)
	$(call STAGE,$(3)) $(4) --shard $(5)/$(SHARDS) --out $$@

endef

# ---- detect: keypoints of one sequence
define rules_detect # det seq
$(call sharded_rule,$(call keypoints,$(1),$(2)),$(DATA) $$(SEMLOC_CLOUDS_$(2)) $(call det_dir,$(1))/detect.opts,detect,--manifest $(DATA) --sequence $(2) --detector $(1) $(DETECT_OPTS) $(DETECT_OPTS_$(1)))
endef

# ---- describe: local descriptors of one sequence
define rules_describe # det feat seq
$(call sharded_rule,$(call descriptors,$(1),$(2),$(3)),$(call keypoints,$(1),$(3)) $$(SEMLOC_CLOUDS_$(3)) $(call feat_dir,$(1),$(2))/describe.opts,describe,--manifest $(DATA) --keypoints $(call keypoints,$(1),$(3)) --feature $(2) $(DESCRIBE_OPTS) $(DESCRIBE_OPTS_$(2)))
endef

# ---- describe: a global feature straight from the manifest
define rules_describe_global # feat seq
$(call sharded_rule,$(call histograms,,$(1),,$(2)),$(DATA) $$(SEMLOC_CLOUDS_$(2)) $(call feat_dir,,$(1))/describe.opts,describe,--manifest $(DATA) --sequence $(2) --feature $(1) $(DESCRIBE_OPTS) $(DESCRIBE_OPTS_$(1)))
endef

# ---- cluster and encode
define rules_dictionary # det feat k
$(call dict_dir,$(1),$(2),$(3))/dictionary.h5: $(call descriptors,$(1),$(2),$(TRAIN_SEQ)) $(RUNS)/cluster.opts | $(BUILD_STAMP)
	$(call STAGE,cluster) --descriptors $$< -k $(3) --seed $(SEED) $(CLUSTER_OPTS) --out $$@
endef
define rules_encode # det feat k seq
$(call sharded_rule,$(call histograms,$(1),$(2),$(3),$(4)),$(call descriptors,$(1),$(2),$(4)) $(call dict_dir,$(1),$(2),$(3))/dictionary.h5,encode,--descriptors $(call descriptors,$(1),$(2),$(4)) --dictionary $(call dict_dir,$(1),$(2),$(3))/dictionary.h5)
endef

# ---- train, classify, score
define rules_classifier # det feat k cls
$(call cls_dir,$(1),$(2),$(3),$(4))/model.h5: $(call histograms,$(1),$(2),$(3),$(TRAIN_SEQ)) $(RUNS)/train-$(4).opts | $(BUILD_STAMP)
	$(call STAGE,train) --histograms $$< --classifier $(4) --seed $(SEED) $(TRAIN_OPTS) $(TRAIN_OPTS_$(4)) --out $$@
$(call cls_dir,$(1),$(2),$(3),$(4))/predictions-$(TEST_SEQ).h5: $(call cls_dir,$(1),$(2),$(3),$(4))/model.h5 $(call histograms,$(1),$(2),$(3),$(TEST_SEQ)) | $(BUILD_STAMP)
	$(call STAGE,classify) --model $$< --histograms $(call histograms,$(1),$(2),$(3),$(TEST_SEQ)) --out $$@
$(call report_dir,$(1),$(2),$(3),$(4))/report.json: $(call cls_dir,$(1),$(2),$(3),$(4))/predictions-$(TEST_SEQ).h5 | $(BUILD_STAMP)
	$(call STAGE_NOTHREADS,score) --predictions $$< --out-dir $(call report_dir,$(1),$(2),$(3),$(4)) --run-info $(call run_info,$(1),$(2),$(3),$(4))
endef

# ---- smooth (SMOOTH=hmm|window): the predictions in frame order (the manifest's
# timestamps when it has them), with the transitions of the model's training labels
define rules_smooth # det feat k cls method
$(call smooth_dir,$(1),$(2),$(3),$(4),$(5))/predictions-$(TEST_SEQ).h5: $(call cls_dir,$(1),$(2),$(3),$(4))/predictions-$(TEST_SEQ).h5 $(call cls_dir,$(1),$(2),$(3),$(4))/model.h5 $(DATA) $(RUNS)/smooth-$(5).opts | $(BUILD_STAMP)
	$(call STAGE_NOTHREADS,smooth) --predictions $$< --model $(call cls_dir,$(1),$(2),$(3),$(4))/model.h5 --manifest $(DATA) --method $(5) $(SMOOTH_OPTS) --out $$@
$(call report_dir,$(1),$(2),$(3),$(4),$(5))/report.json: $(call smooth_dir,$(1),$(2),$(3),$(4),$(5))/predictions-$(TEST_SEQ).h5 | $(BUILD_STAMP)
	$(call STAGE_NOTHREADS,score) --predictions $$< --out-dir $(call report_dir,$(1),$(2),$(3),$(4),$(5)) --run-info $(call run_info,$(1),$(2),$(3),$(4),$(5))
endef

# define a rule set once, however many runs ask for it
define semloc_once # key, rules
$(if $(SEMLOC_DONE_$(1)),,$(eval SEMLOC_DONE_$(1) := 1)$(eval $(2)))
endef

# no stamps (nor folders) for goals that run nothing
# (nor before the dataset's name is known: pipelines/data.mk)
SEMLOC_NO_STAMPS := $(SEMLOC_NAME_PENDING)$(if $(MAKECMDGOALS),$(if $(filter-out help clean-runs clean-demo,$(MAKECMDGOALS)),,1))
define semloc_stamps # det feat cls smooth
$(if $(SEMLOC_NO_STAMPS),,$(call semloc_stamps_write,$(1),$(2),$(3))$(if $(filter-out none,$(4)),$(call write_stamp,$(RUNS)/smooth-$(4).opts,$(SMOOTH_OPTS))))
endef
define semloc_stamps_write # det feat cls
$(if $(call is_global,$(2)),,$(call write_stamp,$(call det_dir,$(1))/detect.opts,$(DETECT_OPTS) $(DETECT_OPTS_$(1))))
$(call write_stamp,$(call feat_dir,$(1),$(2))/describe.opts,$(DESCRIBE_OPTS) $(DESCRIBE_OPTS_$(2)))
$(call write_stamp,$(RUNS)/cluster.opts,seed=$(SEED) $(CLUSTER_OPTS))
$(call write_stamp,$(RUNS)/train-$(3).opts,seed=$(SEED) $(TRAIN_OPTS) $(TRAIN_OPTS_$(3)))
endef

# semloc_run DET FEAT K CLS SMOOTH: every rule from the manifest to the report
# (SMOOTH none or empty: the classifier's own predictions)
define semloc_run
$(call semloc_stamps,$(1),$(2),$(4),$(or $(5),none))
$(if $(filter-out none,$(or $(5),none)),$(call semloc_once,sm_$(1)_$(2)_$(3)_$(4)_$(5),$(call rules_smooth,$(1),$(2),$(3),$(4),$(5))))
$(if $(call is_global,$(2)),\
  $(foreach s,$(sort $(TRAIN_SEQ) $(TEST_SEQ)),$(call semloc_once,dg_$(2)_$(s),$(call rules_describe_global,$(2),$(s)))) \
  $(call semloc_once,cls_global_$(2)_$(4),$(call rules_classifier,,$(2),,$(4))),\
  $(foreach s,$(sort $(TRAIN_SEQ) $(TEST_SEQ)),\
    $(call semloc_once,kp_$(1)_$(s),$(call rules_detect,$(1),$(s))) \
    $(call semloc_once,d_$(1)_$(2)_$(s),$(call rules_describe,$(1),$(2),$(s))) \
    $(call semloc_once,h_$(1)_$(2)_$(3)_$(s),$(call rules_encode,$(1),$(2),$(3),$(s)))) \
  $(call semloc_once,dict_$(1)_$(2)_$(3),$(call rules_dictionary,$(1),$(2),$(3))) \
  $(call semloc_once,cls_$(1)_$(2)_$(3)_$(4),$(call rules_classifier,$(1),$(2),$(3),$(4))))
endef
