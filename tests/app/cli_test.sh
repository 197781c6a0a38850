#!/usr/bin/env bash
# Checks the digfleet command-line contract: help, version, bad flags and the synth subcommand.
set -u
digfleet="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failures=0
passed=0

# expect NAME EXIT_CODE REGEX -- command...
expect() {
  local name="$1" code="$2" pattern="$3"
  shift 4
  local output status
  output="$("$@" 2>&1)"
  status=$?
  if [ "$status" -ne "$code" ] || ! grep -Eq -- "$pattern" <<<"$output"; then
    echo "FAIL $name: exit $status (want $code), output:"
    echo "$output" | head -20
    failures=$((failures + 1))
  else
    echo "ok   $name"
    passed=$((passed + 1))
  fi
}

expect version 0 '^digfleet [0-9]+\.[0-9]+\.[0-9]+$' -- "$digfleet" --version
expect help 0 'synth' -- "$digfleet" --help
expect synth_help 0 '--min-distance' -- "$digfleet" synth --help
expect no_subcommand 106 'subcommand' -- "$digfleet"
expect unknown_subcommand 2 "unknown subcommand 'frobnicate'" -- "$digfleet" frobnicate
expect unknown_flag 109 'unrecognized.*--bogus|--bogus' -- "$digfleet" synth --out "$work/x" --clips 1 --seed 1 --bogus
expect negative_clips 2 '--clips must be at least 1 \(got -2\)' -- "$digfleet" synth --out "$work/neg" --clips -2 --seed 1
expect min_above_max 2 '--min-distance 40.* is above --max-distance 30' -- "$digfleet" synth --out "$work/d" --clips 1 --seed 1 --min-distance 40
expect bad_split 2 "--split: unknown value 'dev'" -- "$digfleet" synth --out "$work/s" --clips 1 --seed 1 --split dev
expect bad_level 2 "--clutter: unknown value 'extreme' \(none, mild, moderate or severe\)" -- "$digfleet" synth --out "$work/c" --clips 1 --seed 1 --clutter extreme
expect negative_seed 105 '--seed' -- "$digfleet" synth --out "$work/ns" --clips 1 --seed -3
mkdir -p "$work/afile" && echo x >"$work/afile/f"
expect preview_under_file 2 '--preview .*cannot be written' -- "$digfleet" synth --out "$work/pv" --clips 1 --seed 1 --preview "$work/afile/f/p.png"
mkdir -p "$work/full" && echo keep >"$work/full/notes.txt"
expect non_empty_out 2 'not empty \(use --force' -- "$digfleet" synth --out "$work/full" --clips 1 --seed 1
for path in "$work/neg" "$work/d" "$work/s" "$work/c" "$work/x" "$work/ns" "$work/pv"; do
  if [ -e "$path" ]; then echo "FAIL wrote $path after an error"; failures=$((failures + 1)); fi
done
[ "$(cat "$work/full/notes.txt")" = keep ] || { echo "FAIL notes.txt changed"; failures=$((failures + 1)); }
expect synth_writes 0 'wrote 2 clips' -- "$digfleet" synth --out "$work/ok" --clips 2 --seed 3 --frames 6 --width 160 --height 120
lines=$(wc -l <"$work/ok/manifest.jsonl")
[ "$lines" -eq 2 ] || { echo "FAIL manifest has $lines lines"; failures=$((failures + 1)); }

expect detect_eval_missing_cnn 1 '--cnn-model /nonexistent/cnn.pt: detector model file not found' -- "$digfleet" detect-eval --data "$work/ok" --detector cnn --cnn-model /nonexistent/cnn.pt
expect detect_eval_bad_detector 1 "--detector: unknown value 'yolo9' \(range, cnn, hog or dnn\)" -- "$digfleet" detect-eval --data "$work/ok" --detector yolo9
expect detect_eval_scale_above_four 105 '--cnn-scales: Value 5 not in range' -- "$digfleet" detect-eval --data "$work/ok" --cnn-scales 1,5
expect preprocess_missing_cnn 1 '--cnn-model /nonexistent/cnn.pt: detector model file not found' -- "$digfleet" preprocess --data "$work/ok" --boxes cnn --cnn-model /nonexistent/cnn.pt
expect train_detector_bad_backend 105 '--backend' -- "$digfleet" train-detector --data "$work/ok" --out "$work/d.pt" --backend svm
expect train_detector_hard_negatives_share 105 '--hard-negatives' -- "$digfleet" train-detector --data "$work/ok" --out "$work/d.pt" --backend cnn --hard-negatives 1.5
expect train_detector_hard_negatives_need_init 1 'mined with the --init model' -- "$digfleet" train-detector --data "$work/ok" --out "$work/d.pt" --backend cnn --hard-negatives 0.3
echo '{"model": {"architecture": "pose-route", "frames": 24}}' >"$work/route.json"
expect train_pose_route_epochs 2 '--epochs does not apply to the pose route' -- "$digfleet" train --config "$work/route.json" --data "$work/ok" --val "$work/ok" --out "$work/r.pt" --epochs 3
expect train_pose_network_needs_route 2 '--pose-network needs a pose route' -- "$digfleet" train --data "$work/ok" --val "$work/ok" --out "$work/r.pt" --pose-network "$work/route.json"
expect train_pose_network_missing 105 '--pose-network' -- "$digfleet" train --config "$work/route.json" --data "$work/ok" --val "$work/ok" --out "$work/r.pt" --pose-network "$work/none.pt"
expect eval_and_model_card 2 '--card with --and-model' -- "$digfleet" eval --data "$work/ok" --and-model /nonexistent/route.pt --card "$work/card.json"
expect eval_and_model_missing 1 '--and-model /nonexistent/route.pt: no such model file' -- "$digfleet" eval --data "$work/ok" --and-model /nonexistent/route.pt
echo '{"training": {"epochs": 2}, "subset": 3}' >"$work/exp.json"
expect experiments_bad_key 2 "exp.json: unknown key 'subset'" -- "$digfleet" experiments --out "$work/exp" --config "$work/exp.json"
[ -e "$work/exp" ] && { echo "FAIL experiments wrote $work/exp after a bad configuration"; failures=$((failures + 1)); }
expect experiments_missing_data 1 'no manifest' -- "$digfleet" experiments --out "$work/exp2" --train "$work/none" --val "$work/ok" --test "$work/ok"
expect experiments_missing_detector 1 'test_detector: .*nope.pt' -- "$digfleet" experiments --out "$work/exp3" --test-detector "$work/nope.pt"
expect finetune_missing_init 105 '--init' -- "$digfleet" finetune --init "$work/none.pt" --data "$work/ok" --val "$work/ok" --out "$work/f.pt" --shots 5
expect finetune_needs_shots 106 '--shots' -- "$digfleet" finetune --init "$work/ok/manifest.jsonl" --data "$work/ok" --val "$work/ok" --out "$work/f.pt"

expect synth_window 0 'wrote 2 clips' -- "$digfleet" synth --out "$work/win" --clips 2 --seed 5 --width 320 --height 240
expect eval_predictions 0 'eval: 2 clips' -- "$digfleet" eval --data "$work/win" --truth-boxes --threads 1 --gss-window 63 --gss-stride 21 --quiet --predictions "$work/pred.jsonl"
python3 - "$work/pred.jsonl" <<'PY' || { echo "FAIL eval --predictions"; failures=$((failures + 1)); }
import json, sys
rows = [json.loads(line) for line in open(sys.argv[1])]
assert len(rows) == 2, rows
for r in rows:
    assert len(r["probabilities"]) == 13 and abs(sum(r["probabilities"]) - 1) < 1e-6, r
    assert r["predicted"] == max(range(13), key=lambda c: r["probabilities"][c]), r
    assert len(r["window_probabilities"]) == 2 and all(len(w) == 13 for w in r["window_probabilities"]), r
PY
expect eval_mirror 0 'eval: 2 clips' -- "$digfleet" eval --data "$work/win" --truth-boxes --threads 1 --gss-window 0 --views 1 --mirror --quiet --json "$work/mirror.json"
grep -q '"mirror": true' "$work/mirror.json" || { echo "FAIL eval --mirror not in the JSON"; failures=$((failures + 1)); }
# Two models averaged: each window's probabilities the mean of the two models' own (the pose
# route through its own front end of 24 frames).
root="$(cd "$(dirname "$0")/../.." && pwd)"
expect eval_alone 0 'eval: 2 clips' -- "$digfleet" eval --data "$work/win" --truth-boxes --threads 1 --gss-window 0 --quiet --predictions "$work/alone.jsonl"
expect eval_route_alone 0 'eval: 2 clips' -- "$digfleet" eval --data "$work/win" --model "$root/models/pose-route.pt" --truth-boxes --threads 1 --gss-window 0 --quiet --predictions "$work/route.jsonl"
expect eval_and_model 0 'eval: 2 clips' -- "$digfleet" eval --data "$work/win" --and-model "$root/models/pose-route.pt" --truth-boxes --threads 1 --gss-window 0 --quiet --predictions "$work/both.jsonl" --json "$work/both.json"
python3 - "$work/alone.jsonl" "$work/route.jsonl" "$work/both.jsonl" "$work/both.json" <<'PY' || { echo "FAIL eval --and-model"; failures=$((failures + 1)); }
import json, sys
alone, route, both = ([json.loads(line) for line in open(f)] for f in sys.argv[1:4])
assert len(both) == 2
for a, r, b in zip(alone, route, both):
    for x, y, z in zip(a["probabilities"], r["probabilities"], b["probabilities"]):
        assert abs((x + y) / 2 - z) < 1e-12, (x, y, z)
assert json.load(open(sys.argv[4]))["and_models"][0].endswith("models/pose-route.pt")
PY
expect preprocess_view 0 'preprocess: 2 clips \(2 written' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-view" --window-start 21 --window-frames 63 --threads 1
expect preprocess_view_beyond 1 '84 frames, the window needs frames 40 to 103' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-beyond" --window-start 40 --window-frames 63 --threads 1
expect preprocess_cnn_scales 0 'preprocess: 2 clips \(2 written' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-cnn" --boxes cnn --cnn-scales 2,1 --cnn-min-score 0.2 --threads 1 --max-clips 2
grep -q '"detector_setup":"model fnv1a [0-9]*, min score 0.2, scales 2 1, region scales 1 0.5 0.25, scale fusion 0.55"' "$work/win/cache-cnn/cache.json" || { echo "FAIL preprocess --cnn-scales not in cache.json"; failures=$((failures + 1)); }
expect preprocess_cnn_same_setup 0 'preprocess: 2 clips \(0 written, 2 reused' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-cnn" --boxes cnn --cnn-scales 2,1 --cnn-min-score 0.2 --threads 1 --max-clips 2
expect preprocess_cnn_other_scales 0 'cached clips came from another manifest, front end or detector: redone' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-cnn" --boxes cnn --threads 1 --max-clips 2
expect preprocess_cnn_one_track 0 'cached clips came from another manifest, front end or detector: redone' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-cnn" --boxes cnn --candidate-tracks 1 --threads 1 --max-clips 2
grep -q '"candidate_tracks"' "$work/win/cache-cnn/cache.json" && { echo "FAIL preprocess --candidate-tracks 1 recorded candidate tracks"; failures=$((failures + 1)); }
expect preprocess_candidate_tracks_zero 105 '--candidate-tracks: Value 0 not in range' -- "$digfleet" preprocess --data "$work/win" --boxes cnn --candidate-tracks 0
expect eval_candidate_tracks_above_sixteen 105 '--candidate-tracks: Value 17 not in range' -- "$digfleet" eval --data "$work/win" --candidate-tracks 17
expect preprocess_fast_flow 0 'cached clips came from another manifest, front end or detector: redone' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-view" --window-start 21 --window-frames 63 --flow-preset fast --threads 1
grep -q '"flow_preset":"fast"' "$work/win/cache-view/cache.json" || { echo "FAIL preprocess --flow-preset fast not in cache.json"; failures=$((failures + 1)); }
expect eval_unknown_flow_preset 105 '--flow-preset: slow not in \{ultrafast,fast,medium\}' -- "$digfleet" eval --data "$work/win" --flow-preset slow
expect recognize_unknown_flow_preset 105 '--flow-preset: slow not in' -- "$digfleet" recognize --video "$work/none.avi" --flow-preset slow
# The camera's motion taken out of the crops: recorded by a cache, by eval's JSON (on unless told
# off); a value that is not on or off is named.
expect preprocess_compensated 0 'preprocess: 2 clips \(2 written' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-steadied" --compensate-camera-motion --threads 1
grep -q '"compensate_camera_motion":true' "$work/win/cache-steadied/cache.json" || { echo "FAIL preprocess --compensate-camera-motion not in cache.json"; failures=$((failures + 1)); }
grep -q 'compensate_camera_motion' "$work/win/cache-view/cache.json" && { echo "FAIL a cache made without --compensate-camera-motion records it"; failures=$((failures + 1)); }
expect eval_compensated 0 'eval: 2 clips' -- "$digfleet" eval --data "$work/win" --truth-boxes --threads 1 --gss-window 0 --views 1 --compensate-camera-motion on --quiet --json "$work/steadied.json"
python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); assert r["compensate_camera_motion"] is True, r' "$work/steadied.json" || { echo "FAIL eval --compensate-camera-motion on not in its JSON"; failures=$((failures + 1)); }
python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); assert r["compensate_camera_motion"] is True, r' "$work/mirror.json" || { echo "FAIL eval compensates shaking windows unless told not to"; failures=$((failures + 1)); }
expect eval_not_compensated 0 'eval: 2 clips' -- "$digfleet" eval --data "$work/win" --truth-boxes --threads 1 --gss-window 0 --views 1 --compensate-camera-motion off --quiet --json "$work/unsteadied.json"
python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); assert r["compensate_camera_motion"] is False, r' "$work/unsteadied.json" || { echo "FAIL eval --compensate-camera-motion off not in its JSON"; failures=$((failures + 1)); }
# A clip's views that follow its whole window's track: recorded by eval's JSON (off unless told).
expect eval_views_follow_whole 0 'eval: 2 clips' -- "$digfleet" eval --data "$work/win" --threads 1 --gss-window 0 --views 3 --views-follow-whole on --quiet --json "$work/follow.json"
python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); assert r["views_follow_whole"] is True and r["views"] == 3 and r["clips"] == 2, r' "$work/follow.json" || { echo "FAIL eval --views-follow-whole on not in its JSON"; failures=$((failures + 1)); }
python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); assert r["views_follow_whole"] is False, r' "$work/mirror.json" || { echo "FAIL eval's views follow the whole clip unless told to"; failures=$((failures + 1)); }
expect eval_views_follow_maybe 104 'Could not convert: --views-follow-whole = maybe' -- "$digfleet" eval --data "$work/win" --views-follow-whole maybe
expect eval_compensate_maybe 104 'Could not convert: --compensate-camera-motion = maybe' -- "$digfleet" eval --data "$work/win" --compensate-camera-motion maybe
# A manifest line without a clip's label, or one that does not parse, is named by file and line.
mkdir -p "$work/nolabel" && printf '{"video":"a.avi","distance_m":3}\n' >"$work/nolabel/manifest.jsonl"
expect eval_no_label 1 'nolabel/manifest.jsonl:1: no label_id' -- "$digfleet" eval --data "$work/nolabel" --quiet --json "$work/nolabel.json"
mkdir -p "$work/badline" && { head -1 "$work/win/manifest.jsonl"; echo '{"video": '; } >"$work/badline/manifest.jsonl"
expect eval_malformed_line 1 'badline/manifest.jsonl:2: ' -- "$digfleet" eval --data "$work/badline" --quiet --json "$work/badline.json"
[ -e "$work/badline.json" ] && { echo "FAIL eval wrote its JSON after a bad manifest"; failures=$((failures + 1)); }
expect eval_no_manifest 1 '--data .*none: no manifest.jsonl' -- "$digfleet" eval --data "$work/none" --quiet --json "$work/none-eval.json"
# eval-stream: a generated command of three gestures through the streaming recognizer and the
# token segmenter, scored against the manifest's segments.
expect synth_sequence 0 'wrote 1 clip ' -- "$digfleet" synth --out "$work/seq" --clips 1 --seed 4 --sequence 3 --width 320 --height 240
expect eval_stream 0 'eval-stream: 1 videos, sequences [01]\.0000, tokens [0-9.]+ \(3 expected' -- "$digfleet" eval-stream --data "$work/seq" --threads 1 --quiet --json "$work/stream.json"
python3 - "$work/stream.json" "$work/seq/manifest.jsonl" <<'PY' || { echo "FAIL eval-stream JSON"; failures=$((failures + 1)); }
import json, sys
r = json.load(open(sys.argv[1]))
clip = json.loads(open(sys.argv[2]).readline())
assert r["videos"] == 1 and r["sequences"] == 1 and r["expected_tokens"] == 3, r
assert r["compensate_camera_motion"] is True, r
run = r["runs"][0]
assert run["expected_tokens"] == [s["label"] for s in clip["segments"]], (run, clip["segments"])
recognized = [t["label"] for t in run["recognized"]]
assert r["recognized_tokens"] == len(recognized), r
assert run["sequence_correct"] == (recognized == run["expected_tokens"]), run
e = r["token_errors"]
assert e["insertions"] == sum(e["insertions_by_class"].values()), e
assert e["deletions"] == sum(e["deletions_by_class"].values()), e
assert len(recognized) == 3 - e["deletions"] + e["insertions"], (recognized, e)
assert abs(r["token_accuracy"] - max(0, 3 - e["substitutions"] - e["deletions"] - e["insertions"]) / 3) < 1e-12, r
assert r["stream_s"] > 8 and r["window_frames"] == 84 and r["stride_frames"] == 4, r
PY
# The stream test scores the tokens `recognize` finds in the same video, and a sweep scores each
# setting from the same windows, the first one being the main result.
seq_video="$work/seq/$(python3 -c 'import json, sys; print(json.loads(open(sys.argv[1]).readline())["video"])' "$work/seq/manifest.jsonl")"
expect recognize_sequence 0 '' -- "$digfleet" recognize --video "$seq_video" --quiet --json "$work/recognized.json"
expect eval_stream_sweep 0 'average  2, enter 0\.40' -- "$digfleet" eval-stream --data "$work/seq" --threads 1 --average-windows 8,2 --enter-threshold 0.6,0.4 --json "$work/sweep.json"
python3 - "$work/stream.json" "$work/recognized.json" "$work/sweep.json" <<'PY' || { echo "FAIL eval-stream against recognize"; failures=$((failures + 1)); }
import json, sys
stream, recognized, sweep = (json.load(open(f)) for f in sys.argv[1:])
assert stream["runs"][0]["recognized"] == recognized["tokens"], (stream["runs"][0], recognized["tokens"])
rows = sweep["sweep"]
assert [(r["average_windows"], r["enter_threshold"]) for r in rows] == [(8, 0.6), (8, 0.4), (2, 0.6), (2, 0.4)], rows
assert abs(rows[1]["exit_threshold"] - 0.2) < 1e-12 and rows[1]["stop_enter_threshold"] == 0.4, rows[1]
assert rows[0]["token_accuracy"] == stream["token_accuracy"] and sweep["runs"] == stream["runs"], rows[0]
PY
expect synth_cut_needs_sequence 2 '--cut-frames 84 needs --sequence' -- "$digfleet" synth --out "$work/cutbad" --clips 1 --seed 1 --cut-frames 84
expect synth_cut 0 'wrote 2 clips' -- "$digfleet" synth --out "$work/cut" --clips 2 --seed 4 --sequence 3 --cut-frames 21 --width 160 --height 120
python3 - "$work/cut/manifest.jsonl" <<'PY' || { echo "FAIL synth --cut-frames manifest"; failures=$((failures + 1)); }
import json, sys
for line in open(sys.argv[1]):
    clip = json.loads(line)
    assert clip["frames"] == 21 and len(clip["boxes"]) == 21, clip["frames"]
    assert clip["activity"] == "sequence-window" and len(clip["sequence"].split(",")) == 3, clip
    assert clip["first_frame"] >= 0 and clip["label_id"] >= 0, clip
    assert all(0 <= s["start_frame"] <= s["end_frame"] < 21 for s in clip["segments"]), clip["segments"]
PY
expect eval_stream_needs_json 106 '--json' -- "$digfleet" eval-stream --data "$work/seq"
expect eval_stream_no_manifest 1 "--data $work/none: no manifest.jsonl" -- "$digfleet" eval-stream --data "$work/none" --json "$work/none.json"
mkdir -p "$work/noseg" && printf '{"video":"a.avi","distance_m":3,"fps":21}\n' >"$work/noseg/manifest.jsonl"
expect eval_stream_no_segments 1 'noseg/manifest.jsonl:1: no segments' -- "$digfleet" eval-stream --data "$work/noseg" --json "$work/noseg.json"
expect eval_stream_missing_model 1 '--model .*nope\.pt' -- "$digfleet" eval-stream --data "$work/seq" --model "$work/nope.pt" --threads 1 --json "$work/nope.json"
expect eval_stream_stop_windows_zero 105 '--stop-enter-windows: Value 0 not in range' -- "$digfleet" eval-stream --data "$work/seq" --json "$work/z.json" --stop-enter-windows 0
expect preprocess_scale_above_four 105 '--cnn-scales: Value 5 not in range' -- "$digfleet" preprocess --data "$work/win" --boxes cnn --cnn-scales 1,5
expect detect_eval_track 0 '"mode": "tracked"' -- "$digfleet" detect-eval --data "$work/win" --track --stride 6 --json "$work/track.json"
python3 - "$work/track.json" <<'PY' || { echo "FAIL detect-eval --track JSON"; failures=$((failures + 1)); }
import json, sys
r = json.load(open(sys.argv[1]))
assert r["mode"] == "tracked" and r["clips"] == 2 and r["frames"] > 0, r
assert [b["min"] for b in r["recall_by_distance"]] == [2, 15, 30], r
for b in r["recall_by_distance"]:
    assert b["boxes"] == 0 or b["recall"] == b["recall_top1"], b  # one box a frame
assert r["false_positives_per_frame"] <= 1, r
PY
expect detect_eval_boxes 0 '"mode": "tracked"' -- "$digfleet" detect-eval --data "$work/win" --track --stride 6 --boxes "$work/boxes.jsonl" --misses "$work/misses.jsonl" --json "$work/track-boxes.json"
python3 - "$work/track-boxes.json" "$work/boxes.jsonl" "$work/misses.jsonl" <<'PY' || { echo "FAIL detect-eval --boxes lines"; failures=$((failures + 1)); }
import json, sys
r = json.load(open(sys.argv[1]))
boxes = [json.loads(l) for l in open(sys.argv[2])]
misses = [json.loads(l) for l in open(sys.argv[3])]
assert len(boxes) == r["frames"], (len(boxes), r["frames"])  # one line per evaluated box
# --misses holds the missed lines of --boxes, without the detection list.
assert misses == [{k: v for k, v in m.items() if k != "all"} for m in boxes if m["best_iou"] < 0.5]
for m in boxes:
    assert len(m["all"]) == m["detections"] <= 1, m  # tracked: the followed box alone
    for d in m["all"]:
        assert len(d) == 5 and 0 <= d[4] <= 1, d
PY
expect detect_eval_one_candidate 0 '"candidate_tracks": 1' -- "$digfleet" detect-eval --data "$work/win" --track --candidate-tracks 1 --track-motion-weight 0.2 --track-drift-weight 0.1 --max-clips 1
expect detect_eval_candidate_tracks_zero 105 '--candidate-tracks: Value 0 not in range' -- "$digfleet" detect-eval --data "$work/win" --track --candidate-tracks 0
expect detect_eval_track_motion 0 '"mode": "tracked"' -- "$digfleet" detect-eval --data "$work/win" --track --motion-weight 0.3 --motion-full 4 --max-clips 1
expect detect_eval_track_reacquire 0 '"mode": "tracked, re-acquiring"' -- "$digfleet" detect-eval --data "$work/win" --track --reacquire --max-clips 1
expect detect_eval_track_region_scales 0 '"mode": "tracked"' -- "$digfleet" detect-eval --data "$work/win" --track --cnn-region-scales 2,1,0.5,0.25 --track-smoothing 1 --max-clips 1
expect detect_eval_region_scale_zero 105 '--cnn-region-scales: Value 0 not in range' -- "$digfleet" detect-eval --data "$work/win" --track --cnn-region-scales 2,0
expect detect_eval_track_smoothing_zero 105 '--track-smoothing: Value 0 not in range' -- "$digfleet" detect-eval --data "$work/win" --track --track-smoothing 0
expect detect_eval_mirror 0 '"detector_setup": "model fnv1a [0-9]+, min score 0.15, scales 2 1 0.5 0.25, region scales 1 0.5 0.25, mirrored, scale fusion 0.55"' -- "$digfleet" detect-eval --data "$work/win" --cnn-mirror --stride 6 --max-clips 1
expect detect_eval_without_fusion 0 '"detector_setup": "model fnv1a [0-9]+, min score 0.15, scales 1 0.5 0.25, region scales 1 0.5 0.25"' -- "$digfleet" detect-eval --data "$work/win" --cnn-scales 1,0.5,0.25 --cnn-scale-fusion 0 --stride 6 --max-clips 1
expect detect_eval_fusion_above_one 105 '--cnn-scale-fusion: Value 1.5 not in range' -- "$digfleet" detect-eval --data "$work/win" --cnn-scale-fusion 1.5
expect detect_eval_track_steady 0 '"mode": "tracked, steady"' -- "$digfleet" detect-eval --data "$work/win" --track --steady --max-clips 1
expect detect_eval_steady_untracked 1 'digfleet detect-eval: --steady makes the followed boxes steady; give --track' -- "$digfleet" detect-eval --data "$work/win" --steady
expect detect_eval_negative_motion_weight 105 '--motion-weight: Value -1 not in range' -- "$digfleet" detect-eval --data "$work/win" --track --motion-weight -1
expect preprocess_time_weight 0 'preprocess: 2 clips \(2 written' -- "$digfleet" preprocess --data "$work/win" --out "$work/win/cache-tw" --time-weight 16 --threads 1 --max-clips 2
grep -q '"time_weight":16.0' "$work/win/cache-tw/cache.json" || { echo "FAIL preprocess --time-weight not in cache.json"; failures=$((failures + 1)); }
expect preprocess_negative_time_weight 105 '--time-weight: Value -1 not in range' -- "$digfleet" preprocess --data "$work/win" --time-weight -1
expect preprocess_negative_start 105 '--window-start' -- "$digfleet" preprocess --data "$work/win" --window-start -1
expect eval_predictions_unwritable 1 '--predictions .*cannot write' -- "$digfleet" eval --data "$work/win" --truth-boxes --threads 1 --gss-window 0 --quiet --predictions "$work/afile/f/p.jsonl"

grammars="$(dirname "$0")/../../interpreter/grammars"
expect grammar_check_ok 0 'assistive.gram: ok, 14 rules' -- "$digfleet" grammar check "$grammars/assistive.gram"
printf 'come = beckoning wave -> approach()\n' >"$work/bad.gram"
expect grammar_check_bad 1 "bad.gram:1:18: unknown gesture 'wave'" -- "$digfleet" grammar check "$work/bad.gram"
expect grammar_check_missing 1 'cannot open grammar file' -- "$digfleet" grammar check "$work/none.gram"
expect interpret_command 0 '"action": "approach"' -- "$digfleet" interpret --grammar "$grammars/assistive.gram" --tokens beckoning,go-up,thumbs-up --json "$work/cmd.json"
grep -q '"distance"' "$work/cmd.json" || { echo "FAIL interpret --json not written"; failures=$((failures + 1)); }
expect interpret_stop 0 '"action": "stop"' -- "$digfleet" interpret --grammar "$grammars/assistive.gram" --tokens beckoning,stop
expect interpret_unknown_token 2 "unknown gesture 'wave' \(token 2\)" -- "$digfleet" interpret --grammar "$grammars/assistive.gram" --tokens beckoning,wave
expect interpret_empty_token 2 "unknown gesture '' \(token 2\)" -- "$digfleet" interpret --grammar "$grammars/assistive.gram" --tokens beckoning,,thumbs-up
expect interpret_decreasing_times 2 '--times must not decrease' -- "$digfleet" interpret --grammar "$grammars/assistive.gram" --tokens beckoning,thumbs-up --times 3,1
expect interpret_nan_time 2 "--times: 'nan' is not a finite number" -- "$digfleet" interpret --grammar "$grammars/assistive.gram" --tokens beckoning,thumbs-up --times 0,nan
expect grammar_check_folder 1 'is a folder, not a grammar file' -- "$digfleet" grammar check "$grammars"
expect interpret_timeout 0 '"kind": "timed-out"' -- "$digfleet" interpret --grammar "$grammars/assistive.gram" --tokens beckoning,thumbs-up --times 0,9

# compare: two prediction files (eval --predictions) on the same clips, paired, clustered by the
# manifest's performers (the hand-computed case of PairedComparison's tests).
mkdir -p "$work/cmp"
for i in 0 1 2 3 4 5; do
  performer=7; [ "$i" -ge 3 ] && performer=3
  echo "{\"video\":\"c$i.mp4\",\"performer\":$performer}" >>"$work/cmp/manifest.jsonl"
done
predictions() {  # FILE then six predicted labels for truths 1 1 1 1 1 1
  local file="$1" i=0; shift
  : >"$file"
  for p in "$@"; do echo "{\"video\":\"c$i.mp4\",\"truth\":1,\"predicted\":$p}" >>"$file"; i=$((i + 1)); done
}
predictions "$work/cmp/a.jsonl" 1 1 0 0 1 0
predictions "$work/cmp/b.jsonl" 1 0 1 1 1 0
expect compare_paired 0 'accuracy A 50.0 %, B 66.7 %, B - A 16.7 points' -- "$digfleet" compare "$work/cmp/a.jsonl" "$work/cmp/b.jsonl" --data "$work/cmp"
expect compare_clustered 0 'standard error 16.7 points clustered by performer, 30.7 with the clips independent' -- "$digfleet" compare "$work/cmp/a.jsonl" "$work/cmp/b.jsonl" --data "$work/cmp" --json "$work/cmp/out.json"
grep -q '"only_b_right": 2' "$work/cmp/out.json" || { echo "FAIL compare --json has no only_b_right 2"; failures=$((failures + 1)); }
expect compare_performer 0 'performer 3: 3 clips, A 33.3 %, B 66.7 %' -- "$digfleet" compare "$work/cmp/a.jsonl" "$work/cmp/b.jsonl" --data "$work/cmp"
expect compare_missing_file 1 'none.jsonl: cannot be read' -- "$digfleet" compare "$work/cmp/none.jsonl" "$work/cmp/b.jsonl" --data "$work/cmp"
head -3 "$work/cmp/b.jsonl" >"$work/cmp/short.jsonl"
expect compare_missing_clip 1 'short.jsonl: no prediction for c3.mp4' -- "$digfleet" compare "$work/cmp/a.jsonl" "$work/cmp/short.jsonl" --data "$work/cmp"
{ cat "$work/cmp/b.jsonl"; echo '{"video": "c9.mp4", "truth"'; } >"$work/cmp/broken.jsonl"
expect compare_malformed_line 1 'broken.jsonl:7: ' -- "$digfleet" compare "$work/cmp/a.jsonl" "$work/cmp/broken.jsonl" --data "$work/cmp"
sed 's/"truth":1/"truth":2/' "$work/cmp/b.jsonl" >"$work/cmp/other.jsonl"
expect compare_other_dataset 1 'c0.mp4: truth 1 in .* but 2 in .*other.jsonl' -- "$digfleet" compare "$work/cmp/a.jsonl" "$work/cmp/other.jsonl" --data "$work/cmp"
expect compare_no_manifest 1 '--data .*: no manifest.jsonl' -- "$digfleet" compare "$work/cmp/a.jsonl" "$work/cmp/b.jsonl" --data "$work/none"

# scripts/check_recall.py, the check of `make detector-targets`: each band's figure, and an exit
# status that says whether every target was met.
check_recall="$(dirname "$0")/../../scripts/check_recall.py"
printf '%s' '{"recall_by_distance":[{"min":2.0,"max":15.0,"boxes":364,"recall":0.9807692307692307},{"min":15.0,"max":30.0,"boxes":378,"recall":0.9497354497354498}]}' >"$work/recall.json"
expect check_recall_met 0 '2-15 m: 98.08 % \(357 of 364 boxes\), target 98 %: met' -- python3 "$check_recall" "$work/recall.json" 2:15:0.98
expect check_recall_missed 1 '15-30 m: 94.97 % \(359 of 378 boxes\), target 95 %: MISSED' -- python3 "$check_recall" "$work/recall.json" 2:15:0.98 15:30:0.95
expect check_recall_no_band 1 'no band 30-50 m' -- python3 "$check_recall" "$work/recall.json" 30:50:0.5
expect check_recall_bad_target 2 '2-15: a target is MIN:MAX:RECALL' -- python3 "$check_recall" "$work/recall.json" 2-15
expect check_recall_unreadable 2 'nothing.json: cannot read recall_by_distance' -- python3 "$check_recall" "$work/nothing.json" 2:15:0.98

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
