# Batch evaluation of the toolkit against known truth: scenes on a table -> sq-filter
# (table plane, object cluster) -> sq-fit (both solvers, above the estimated table) -> sq-grasp
# (both hands, same plane) -> sq-eval score (against the TRUE shape and table) -> CSV, Markdown
# report, plots and pictures. TABLE_RADIUS=0 makes object-only clouds and skips sq-filter (the fit
# and the grasp are then given the scene's true table).
#
#   make -C scripts eval -j2                  # the paper's experiment: 6 objects x 10 trials (+ YCB meshes)
#   make -C scripts eval TRIALS=3 OUT=/tmp/e  # smaller, elsewhere
#   make -C scripts scores SHARD=1 NSHARDS=4  # one quarter of the scenes (for GNU parallel / Slurm)
#   make -C scripts report                    # aggregate whatever scores exist
#   make -C scripts golden                    # regenerate tests/golden/expected and chain/ (review the diff!)
#   make -C scripts parts -j2                 # multi-superquadric vs single fit on four YCB meshes
#   make -C scripts parts-batch               # the same in one program (sq-eval batch --parts)
#   make -C scripts results                   # docs/results.md from the benchmarks (scripts/results.sh)
#   make -C scripts sim -j2                   # the paper's 6 objects and 8 YCB meshes x 10 trials through the
#                                             # chain, each best grasp simulated (sq-eval simulate): $(OUT)/sim.md
#
# Every step is a file target, so -j runs scenes in parallel and a rerun redoes only what changed
# (a rebuilt tool reruns its step and what follows). All outputs are written atomically by the tools.
SHELL := /bin/bash
.DELETE_ON_ERROR:
# Keep every intermediate file (truth, fits, grasps): they are results to inspect, and reruns need them.
.SECONDARY:
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))..)
BUILD ?= $(ROOT)/build
OUT ?= $(BUILD)/eval
SHARED ?= $(abspath $(ROOT)/../shared/data)
ROBOT ?= $(ROOT)/robot/icub.yaml
TRIALS ?= 10
SOLVERS ?= ipopt ceres
NOISE ?= 0.002
OUTLIERS ?= 0
# The visible table kept around the object [m] (sq-filter removes it again), and sq-filter's voxel:
# 2 mm, about one pixel's footprint of sq-eval's 320 x 240 camera at 0.5 m. At 0.1 m the visible
# table next to the cereal box is a 0.14 m patch, below sq-filter's least table size (0.15 m):
# sq-filter --up 0,0,1 refuses it (exit 4; seeds 1-6 of sq-eval scene --object cereal_box).
TABLE_RADIUS ?= 0.15
VOXEL ?= 0.002
SCENE_ARGS ?=
FILTER_ARGS ?=
FIT_ARGS ?=
GRASP_ARGS ?= --hand both
SCORE_ARGS ?=
SHARD ?= 0
NSHARDS ?= 1
EVAL := $(BUILD)/tools/sq-eval
FIT := $(BUILD)/tools/sq-fit
GRASP := $(BUILD)/tools/sq-grasp
FILTER := $(BUILD)/tools/sq-filter
WITH_FILTER := $(if $(filter-out 0 0.0,$(TABLE_RADIUS)),1,)

# The paper's six objects (Table I), from sq-eval's catalogue (`sq-eval scene --object NAME`). The
# paper's exact dimensions are not in our notes: these are six plausible household objects of the
# kind it grasps (docs/sq-eval.md); say so wherever the numbers are quoted.
PAPER_OBJECTS := bottle cereal_box ball mug sponge toy_car
# The YCB meshes when ../shared/data is present (true shapes with real self-occlusion).
YCB_OBJECTS := $(if $(wildcard $(SHARED)/ycb),YcbCrackerBox YcbGelatinBox YcbMasterChefCan YcbMustardBottle YcbPottedMeatCan YcbFoamBrick YcbPowerDrill YcbBanana)
OBJECTS ?= $(PAPER_OBJECTS) $(YCB_OBJECTS)

# Grasps are evaluated when sq-grasp is built (WITH_GRASP=1), else the batch scores fits only.
WITH_GRASP ?= $(if $(wildcard $(GRASP)),1,)
ifneq ($(filter eval scores,$(or $(MAKECMDGOALS),eval)),)
  missing := $(filter-out $(wildcard $(EVAL) $(FIT) $(if $(WITH_FILTER),$(FILTER))),$(EVAL) $(FIT) $(if $(WITH_FILTER),$(FILTER)))
  $(if $(missing),$(error missing $(missing): build the tools first (cmake --build $(BUILD))))
  $(if $(WITH_GRASP),,$(warning $(GRASP) is not built: scoring fits only))
endif

trials := $(shell seq -w 0 $$(($(TRIALS) - 1)))
all_scenes := $(foreach o,$(OBJECTS),$(foreach t,$(trials),$(o)/$(t)))
# This shard's scenes: every NSHARDS-th, starting at SHARD.
scenes := $(foreach i,$(shell seq $$(($(SHARD) + 1)) $(NSHARDS) $(words $(all_scenes))),$(word $(i),$(all_scenes)))
scores := $(foreach s,$(scenes),$(foreach v,$(SOLVERS),$(OUT)/scenes/$(s)/score-$(v).json))
n_scores := $(shell echo $$(( $(words $(all_scenes)) * $(words $(SOLVERS)) )))
all_scores = $(wildcard $(OUT)/scenes/*/*/score-*.json)

obj = $(word 1,$(subst /, ,$*))
trial = $(word 2,$(subst /, ,$*))
shape_args = $(if $(filter $(PAPER_OBJECTS),$(obj)),--object $(obj),--mesh $(SHARED)/ycb/$(obj)/textured_simple_reoriented.obj)
progress = printf '[eval %s] %s\n' "$$(date +%T)"

.PHONY: eval scores report golden clean help parts parts-batch results sim
eval: $(OUT)/report.md
scores: $(scores)
help:
	@sed -n '2,16p' $(lastword $(MAKEFILE_LIST))

# Scene: cloud, truth and table plane; the seed is the trial number, so each trial has fresh
# noise, pose and camera jitter.
$(OUT)/scenes/%/cloud.pcd $(OUT)/scenes/%/truth.json $(OUT)/scenes/%/table.json: $(EVAL)
	@mkdir -p $(@D) && $(progress) "scene $*"
	@$(EVAL) scene -q $(shape_args) --name $(obj) --seed $$((10#$(trial) + 1)) --noise $(NOISE) \
	  --outliers $(OUTLIERS) --table-radius $(TABLE_RADIUS) $(SCENE_ARGS) -o $(@D)/cloud.pcd --truth $(@D)/truth.json \
	  --table $(@D)/table.json

# Filter: the support plane (plane.json, estimated: what the fit and the grasp are given) and the
# object cluster (object.pcd). A scene where sq-filter finds no plane or object (exit 3/4) leaves an
# empty object file and a plane document saying so; the fit then records the failure.
ifneq ($(WITH_FILTER),)
$(OUT)/scenes/%/object.pcd $(OUT)/scenes/%/plane.json: $(OUT)/scenes/%/cloud.pcd $(FILTER)
	@$(progress) "filter $*"
	@$(FILTER) -q --up 0,0,1 --voxel $(VOXEL) $(FILTER_ARGS) --table $(@D)/plane.json $< -o $(@D)/object.pcd \
	  || { rc=$$?; [ $$rc -eq 3 ] || [ $$rc -eq 4 ] || exit $$rc; : > $(@D)/object.pcd; \
	  echo '{"status": "sq-filter failed (exit '$$rc')"}' > $(@D)/plane.json; }
else
$(OUT)/scenes/%/object.pcd: $(OUT)/scenes/%/cloud.pcd
	@cp $< $@
$(OUT)/scenes/%/plane.json: $(OUT)/scenes/%/table.json
	@cp $< $@
endif

# Fit and grasp, one rule pair per solver. A solver that finds no valid model (exit 4) still leaves
# a document saying so, which the score records as a failure instead of stopping the batch.
# The pseudo-solver "parts" is sq-fit --parts (Ceres): the multi-superquadric model.
solver_flags = $(if $(filter parts,$(1)),--solver ceres --parts,--solver $(1))
define solver_rules
$(OUT)/scenes/%/fit-$(1).json: $(OUT)/scenes/%/object.pcd $(OUT)/scenes/%/plane.json $(FIT)
	@$$(progress) "fit $$* $(1)"
	@if [ ! -s $$< ]; then echo '{"fit": {"solver": "$(1)", "status": "failed (sq-filter found no object)"}}' > $$@; \
	else $(FIT) -q $(call solver_flags,$(1)) --table $(OUT)/scenes/$$*/plane.json $(FIT_ARGS) $$< -o $$@ || { rc=$$$$?; \
	  [ $$$$rc -eq 4 ] || exit $$$$rc; echo '{"fit": {"solver": "$(1)", "status": "failed (sq-fit exit 4)"}}' > $$@; }; fi
$(OUT)/scenes/%/grasp-$(1).json: $(OUT)/scenes/%/fit-$(1).json $(OUT)/scenes/%/plane.json $(GRASP) $(ROBOT)
	@$$(progress) "grasp $$* $(1)"
	@if grep -q '"superquadric"' $$<; then \
	  $(GRASP) -q --robot $(ROBOT) --table $(OUT)/scenes/$$*/plane.json $(GRASP_ARGS) $$< -o $$@ || { rc=$$$$?; \
	  [ $$$$rc -eq 4 ] || exit $$$$rc; [ -s $$@ ] || echo '{"best": -1, "grasps": [], "status": "no feasible grasp"}' > $$@; }; \
	else echo '{"best": -1, "grasps": [], "status": "no model"}' > $$@; fi
$(OUT)/scenes/%/score-$(1).json: $(OUT)/scenes/%/truth.json $(OUT)/scenes/%/fit-$(1).json $(if $(WITH_GRASP),$(OUT)/scenes/%/grasp-$(1).json) $(EVAL)
	@$(EVAL) score -q --truth $$< --fit $(OUT)/scenes/$$*/fit-$(1).json \
	  $(if $(WITH_GRASP),--grasp $(OUT)/scenes/$$*/grasp-$(1).json) --scene $$* $(SCORE_ARGS) -o $$@
	@$$(progress) "score $$* $(1) ($$$$(find $(OUT)/scenes -name 'score-*.json' | wc -l)/$(n_scores) scored)"
endef
$(foreach v,$(SOLVERS),$(eval $(call solver_rules,$(v))))

# Pictures: the first trial of every object with the first solver.
render_solver := $(firstword $(SOLVERS))
renders := $(foreach o,$(OBJECTS),$(OUT)/pictures/$(o).png)
$(OUT)/pictures/%.png: $(OUT)/scenes/%/$(word 1,$(trials))/score-$(render_solver).json
	@mkdir -p $(@D) && $(progress) "render $*"
	@d=$(OUT)/scenes/$*/$(word 1,$(trials)); $(EVAL) render -q --cloud $$d/cloud.pcd --truth $$d/truth.json \
	  $$(grep -q '"superquadric"' $$d/fit-$(render_solver).json && echo --fit $$d/fit-$(render_solver).json) \
	  $$(grep -qs '"hand"' $$d/grasp-$(render_solver).json && echo --grasp $$d/grasp-$(render_solver).json) -o $@

$(OUT)/report.md: $(scores) $(renders) $(EVAL)
	@$(MAKE) --no-print-directory report

report:
	@mkdir -p $(OUT)/plots
	@ls $(all_scores) > $(OUT)/scores.txt
	@{ echo "Produced by \`make -C scripts eval TRIALS=$(TRIALS) NOISE=$(NOISE) OUTLIERS=$(OUTLIERS) TABLE_RADIUS=$(TABLE_RADIUS)\` on $$(date -u +%F) ($$(nproc) cores)."; \
	   echo "Objects: $(OBJECTS)."; echo; \
	   for o in $(OBJECTS); do [ -f $(OUT)/pictures/$$o.png ] && echo "![$$o](pictures/$$o.png)"; done; true; } > $(OUT)/preamble.md
	@$(EVAL) aggregate -q --list $(OUT)/scores.txt --csv $(OUT)/results.csv --plots $(OUT)/plots \
	  --title "sq-eval: fit and grasp against known truth" --preamble $(OUT)/preamble.md -o $(OUT)/report.md.tmp
	@sed 's#](\([a-z_]*\.png\))#](plots/\1)#' $(OUT)/report.md.tmp > $(OUT)/report.md && rm -f $(OUT)/report.md.tmp
	@$(progress) "report $(OUT)/report.md ($$(wc -l < $(OUT)/scores.txt) score files)"

# The physics judge: the best grasp of every scene of SIM_OBJECTS simulated on the true object
# (sq-eval simulate, MuJoCo), the success rate per object beside the geometric checks and the
# trials where they disagree, in $(OUT)/sim.md (sq-eval aggregate of $(OUT)/sim.jsonl, the score
# files with their simulation blocks); every failed trial with its cause in $(OUT)/sim_failures.md
# (scripts/sim_diagnose.py). A grasp document without a candidate (exit 4) is recorded as
# "no_candidate", a failure. The YCB set is YCB_OBJECTS: eight of the nine meshes, not YcbScissors
# (0.02 m thick and flat on the table: the batch's object list leaves it to `make parts`).
SIM_OBJECTS ?= $(PAPER_OBJECTS) $(YCB_OBJECTS)
SIM_SOLVER ?= ceres
SIM_ARGS ?=
sims := $(foreach o,$(SIM_OBJECTS),$(foreach t,$(trials),$(OUT)/scenes/$(o)/$(t)/sim-$(SIM_SOLVER).json))
$(OUT)/scenes/%/sim-$(SIM_SOLVER).json: $(OUT)/scenes/%/truth.json $(OUT)/scenes/%/grasp-$(SIM_SOLVER).json \
    $(OUT)/scenes/%/score-$(SIM_SOLVER).json $(ROBOT)
	@$(EVAL) simulate -q --truth $< --grasp $(OUT)/scenes/$*/grasp-$(SIM_SOLVER).json --robot $(ROBOT) $(SIM_ARGS) -o $@ \
	  || { rc=$$?; [ $$rc -eq 4 ] || exit $$rc; echo '{"simulation": {"success": false, "outcome": "no_candidate"}}' > $@; }
	@$(progress) "simulate $* $$(grep -o '"outcome": "[a-z_]*"' $@)"
sim: $(sims)
	@python3 $(ROOT)/scripts/sim_report.py $(OUT) $(SIM_SOLVER) $(SIM_OBJECTS) > $(OUT)/sim.jsonl
	@$(EVAL) aggregate -q $(OUT)/sim.jsonl --title "sq-eval simulate: the chosen grasps lifted in MuJoCo" -o $(OUT)/sim.md
	@python3 $(ROOT)/scripts/sim_diagnose.py --eval $(EVAL) --robot $(ROBOT) $(OUT) $(SIM_SOLVER) $(SIM_OBJECTS) > $(OUT)/sim_failures.md
	@sed -n '/^## Simulated/,$$p' $(OUT)/sim.md; echo; cat $(OUT)/sim_failures.md

# Multi-superquadric models against the single fit: four YCB meshes, both models fitted
# to the same scenes with the table plane, grasped and scored; the report in $(PARTS_OUT)/report.md.
PARTS_OBJECTS ?= YcbPowerDrill YcbMustardBottle YcbBanana YcbScissors
PARTS_TRIALS ?= 5
PARTS_OUT ?= $(BUILD)/eval-parts
parts:
	@$(if $(wildcard $(SHARED)/ycb),,$(error parts: $(SHARED)/ycb is absent))
	@$(MAKE) --no-print-directory eval OUT=$(PARTS_OUT) OBJECTS="$(PARTS_OBJECTS)" SOLVERS="ceres parts" \
	  TRIALS=$(PARTS_TRIALS) FIT_TABLE=1
	@t=$$(seq -w 0 $$(($(PARTS_TRIALS) - 1)) | head -1); for o in $(PARTS_OBJECTS); do d=$(PARTS_OUT)/scenes/$$o/$$t; \
	  $(EVAL) render -q --cloud $$d/cloud.pcd --truth $$d/truth.json --fit $$d/fit-parts.json \
	    $$(grep -qs '"hand"' $$d/grasp-parts.json && echo --grasp $$d/grasp-parts.json) -o $(PARTS_OUT)/pictures/$$o-parts.png; done
	@# The real drill cloud of superquadric-lib: both models, and pictures of them.
	@d=$(PARTS_OUT)/example-drill; mkdir -p $$d; for m in single parts; do \
	  $(FIT) -q $$([ $$m = parts ] && echo --parts) $(SHARED)/superquadric-lib/example-drill -o $$d/fit-$$m.json && \
	  $(EVAL) render -q --cloud $(SHARED)/superquadric-lib/example-drill --fit $$d/fit-$$m.json -o $$d/$$m.png; done
	@$(progress) "parts: $(PARTS_OUT)/report.md, pictures/*-parts.png, example-drill/"

# The same comparison in one program (sq-eval batch --parts: a ceres and a ceres+parts line per
# scene, in process, the meshes in turn, scene i with seed i + 1): PARTS_BATCH scenes.
PARTS_BATCH ?= 40
parts-batch:
	@$(if $(wildcard $(SHARED)/ycb),,$(error parts-batch: $(SHARED)/ycb is absent))
	@mkdir -p $(PARTS_OUT)/batch
	@$(EVAL) batch -q --objects mesh --mesh $$(echo $(foreach o,$(PARTS_OBJECTS),$(SHARED)/ycb/$(o)/textured_simple_reoriented.obj) | tr ' ' ,) \
	  --count $(PARTS_BATCH) --noise $(NOISE) --table-radius $(TABLE_RADIUS) --voxel $(VOXEL) --robot $(ROBOT) --parts \
	  --workers 2 -o $(PARTS_OUT)/batch/scores.jsonl
	@$(EVAL) aggregate -q $(PARTS_OUT)/batch/scores.jsonl --csv $(PARTS_OUT)/batch/results.csv \
	  --title "sq-eval batch --parts: single vs multi-superquadric fits" -o $(PARTS_OUT)/batch/report.md
	@$(progress) "parts-batch: $(PARTS_OUT)/batch/report.md"

# The golden cases of the chain (scripts/golden_chain.sh): each case's outputs, without its inputs.
# A case that needs ../shared/data keeps its committed files when the data is absent. The stereo
# cloud is committed with its finite points only (149 KB instead of the organized 4.9 MB): compare
# compares the finite points.
GOLDEN_CASES := stereo-cloud sq-filter sq-filter-mug sq-fit sq-grasp
golden: $(EVAL)
	rm -rf $(ROOT)/tests/golden/expected.new
	$(ROOT)/scripts/golden.sh $(BUILD) $(ROOT)/tests/golden/expected.new
	rm -rf $(ROOT)/tests/golden/expected && mv $(ROOT)/tests/golden/expected.new $(ROOT)/tests/golden/expected
	set -e; for c in $(GOLDEN_CASES); do \
	  tmp=$$(mktemp -d); rc=0; $(ROOT)/scripts/golden_chain.sh $(BUILD) $$tmp $$c || rc=$$?; \
	  if [ $$rc -eq 77 ]; then rm -rf $$tmp; continue; fi; [ $$rc -eq 0 ]; \
	  if [ $$c = stereo-cloud ]; then $(FILTER) -q $$tmp/cloud.pcd --voxel 0 --density-min 0 --outlier-k 0 \
	    --plane off --no-cluster --format pcd-compressed -o $$tmp/cloud.pcd; fi; \
	  rm -rf $$tmp/inputs $(ROOT)/tests/golden/chain/$$c; mkdir -p $(ROOT)/tests/golden/chain; \
	  mv $$tmp $(ROOT)/tests/golden/chain/$$c; chmod 755 $(ROOT)/tests/golden/chain/$$c; done
	@echo "golden: regenerated tests/golden/expected and tests/golden/chain; review with: git diff --stat tests/golden"

# The headline figures, regenerated (bounded; RESULTS_ARGS=--full adds the heavy sections).
RESULTS_OUT ?= $(ROOT)/docs/results.md
RESULTS_ARGS ?=
results:
	$(ROOT)/scripts/results.sh $(BUILD) $(RESULTS_OUT) $(RESULTS_ARGS)

clean:
	rm -rf $(OUT)
