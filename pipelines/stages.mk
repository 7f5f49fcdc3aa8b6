# The machinery every generated rule uses. The rules themselves, the paths,
# the run record and the grid's cells are generated from the pipeline's
# declaration into $(BUILD)/pipeline.mk (pipelines/declared.mk includes it):
# semloc_rule_<n> is one artifact's rule, semloc_run the rules of one run.

comma := ,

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

# $(call semloc_once,KEY,RULE,args...): $(call RULE,args...) is evaluated once
# however many runs ask for it (KEY: the artifact's path), so runs and the grid
# share every detect/describe/cluster result, and each stamp is written once.
semloc_once = $(if $(SEMLOC_DONE_$(1)),,$(eval SEMLOC_DONE_$(1) := 1)$(eval $(call $(2),$(3),$(4),$(5),$(6),$(7),$(8),$(9),$(10),$(11),$(12))))

# no stamps (nor folders) for goals that run nothing
# (nor before the dataset's name and the declaration are known: pipelines/data.mk, declared.mk)
SEMLOC_NO_STAMPS := $(SEMLOC_NAME_PENDING)$(SEMLOC_DECL_PENDING)$(if $(MAKECMDGOALS),$(if $(filter-out help clean-runs clean-demo,$(MAKECMDGOALS)),,1))
