#!/usr/bin/env bash
# nerp datagen / render / bench datagen end to end: same bytes whatever --jobs, resume redoes
# only what is missing, bad configs fail before any work naming the key, pictures are written.
source "$(dirname "$0")/../support/cli.bash" "$@"
config="$root/configs/datagen.yaml"
small=(--config "$config" --problems 12 -q scene.num_objects=3
       datagen.problems_per_shard=4 datagen.render_scale=0.25 datagen.points_per_object=64)
sums() { (cd "$1" && sha256sum shard-*.h5); }

"$nerp" datagen "${small[@]}" --seed 3 --jobs 1 --out "$tmp/a" >"$tmp/log" 2>&1 || fail "datagen --jobs 1: $(cat "$tmp/log")"
"$nerp" datagen "${small[@]}" --seed 3 --jobs 2 --out "$tmp/b" >"$tmp/log" 2>&1 || fail "datagen --jobs 2: $(cat "$tmp/log")"
[[ $(ls "$tmp/a"/shard-*.h5 | wc -l) -eq 3 ]] || fail "expected 3 shards: $(ls "$tmp/a")"
[[ "$(sums "$tmp/a")" == "$(sums "$tmp/b")" ]] || fail "--jobs 1 and --jobs 2 gave different shards"
cmp -s "$tmp/a/manifest.json" "$tmp/b/manifest.json" || fail "manifests differ between --jobs 1 and 2"
# The manifest's checksums are the files' SHA-256.
for f in "$tmp/a"/shard-*.h5; do
  grep -q "$(sha256sum "$f" | cut -d' ' -f1)" "$tmp/a/manifest.json" || fail "manifest lacks the sha256 of $f"
done
grep -q '"format": "nerp-dataset-1"' "$tmp/a/manifest.json" || fail "manifest lacks the format"

# Resume: delete one shard, rerun: only it is redone, with the same bytes.
before=$(sums "$tmp/a")
rm "$tmp/a/shard-00001.h5"
out=$("$nerp" datagen "${small[@]}" --seed 3 --jobs 2 --out "$tmp/a" 2>&1) || fail "resume failed: $out"
grep -q "1 shards made, 2 reused" <<<"$out" || fail "resume did not redo exactly one shard: $out"
[[ "$(sums "$tmp/a")" == "$before" ]] || fail "resumed shard differs"
cmp -s "$tmp/a/manifest.json" "$tmp/b/manifest.json" || fail "manifest differs after resume"
# A shard damaged in place (same size) is found by its SHA-256 and redone, to the same bytes.
printf 'XXXX' | dd of="$tmp/a/shard-00000.h5" bs=1 seek=2000 conv=notrunc 2>/dev/null
out=$("$nerp" datagen "${small[@]}" --seed 3 --jobs 2 --out "$tmp/a" 2>&1) || fail "resume after damage failed: $out"
grep -q "1 shards made, 2 reused" <<<"$out" || fail "damaged shard not redone: $out"
[[ "$(sums "$tmp/a")" == "$before" ]] || fail "redone shard differs"
# Another seed into the same folder is refused.
msg=$("$nerp" datagen "${small[@]}" --seed 4 --out "$tmp/a" 2>&1) && fail "other seed accepted"
grep -q "another seed (3)" <<<"$msg" || fail "other-seed error does not say seed: $msg"

# Render.
out=$("$nerp" render --data "$tmp/a" --problem 2 --out "$tmp/pics" 2>&1) || fail "render failed: $out"
for f in initial_rgb.png initial_depth.png initial_mask.png target_rgb.png target_depth.png \
         target_mask.png initial_clouds.ply target_clouds.ply top_down.png; do
  [[ -s "$tmp/pics/$f" ]] || fail "render did not write $f"
done
head -1 "$tmp/pics/initial_clouds.ply" | grep -q ply || fail "not a PLY file"
# Frames: the files a real camera gives, the same noise draws for the same seed.
out=$("$nerp" render --data "$tmp/a" --problem 2 --out "$tmp/fr1" --frames --noise 0.001 0.002 \
  --seed 5 2>&1) || fail "render --frames failed: $out"
"$nerp" render --data "$tmp/a" --problem 2 --out "$tmp/fr2" --frames --noise 0.001 0.002 \
  --seed 5 >/dev/null 2>&1 || fail "second render --frames failed"
for v in initial target; do
  for f in color.png depth.png camera.json; do
    [[ -s "$tmp/fr1/$v/$f" ]] || fail "render --frames did not write $v/$f"
  done
  cmp -s "$tmp/fr1/$v/depth.png" "$tmp/fr2/$v/depth.png" || fail "$v/depth.png differs for one seed"
  grep -q '"T_base_camera"' "$tmp/fr1/$v/camera.json" || fail "$v/camera.json has no pose"
  grep -q '"depth_scale": 0.00025' "$tmp/fr1/$v/camera.json" || fail "$v/camera.json: not 0.25 mm"
done
"$nerp" render --data "$tmp/a" --problem 2 --out "$tmp/fr3" --frames --noise 0.001 0.002 \
  --seed 6 >/dev/null 2>&1 || fail "third render --frames failed"
cmp -s "$tmp/fr1/initial/depth.png" "$tmp/fr3/initial/depth.png" && fail "the noise ignores --seed"
msg=$("$nerp" render --data "$tmp/a" --problem 2 --out "$tmp/fr4" --frames --noise 0.001 2>&1) &&
  fail "--noise with one value accepted"
grep -q -- "--noise" <<<"$msg" || fail "bad --noise error unclear: $msg"
msg=$("$nerp" render --data "$tmp/a" --problem 99 --out "$tmp/pics" 2>&1) && fail "problem 99 accepted"
grep -q "out of range" <<<"$msg" || fail "bad --problem error unclear: $msg"
# Damaged datasets are clear errors naming the file.
sed -i 's/nerp-dataset-1/nerp-dataset-9/' "$tmp/b/manifest.json"
msg=$("$nerp" render --data "$tmp/b" --problem 0 --out "$tmp/pics" 2>&1) && fail "wrong format accepted"
grep -q "manifest.json: format: expected 'nerp-dataset-1', found 'nerp-dataset-9'" <<<"$msg" || fail "format error unclear: $msg"
rm "$tmp/a/shard-00002.h5"
msg=$("$nerp" render --data "$tmp/a" --problem 0 --out "$tmp/pics" 2>&1) && fail "missing shard accepted"
grep -q "shard-00002.h5: shard missing" <<<"$msg" || fail "missing-shard error unclear: $msg"

# Bad configs: non-zero exit, the key named, nothing written.
bad() {  # expected-text, args...
  local want="$1"; shift
  msg=$("$nerp" datagen --config "$config" --out "$tmp/never" -q "$@" 2>&1) && fail "accepted: $*"
  grep -q -- "$want" <<<"$msg" || fail "error for '$*' does not name $want: $msg"
  [[ ! -e "$tmp/never" ]] || fail "'$*' wrote output before failing"
}
bad "scene.table_size_x" "scene.table_size_x=[-0.6, 0.9]"
bad "datagen.points_per_object" "datagen.points_per_object=-1"
bad "camera.width" "camera.width=-640"
bad "camera.cx: expected a principal point" "camera.cx=.inf"
bad "camera.fx: expected a focal length" "camera.fx=1e300"
bad "camera.fy: expected a number" "camera.fy=.nan"
bad "scene.num_objects" scene.num_objects=8 "scene.table_size_x=[0.1, 0.1]" "scene.table_size_y=[0.1, 0.1]"
bad "scene.num_objects" scene.num_objects=9
bad "scene.num_objcts" scene.num_objcts=3
bad "problems" --problems -5
# A file in the way of --out is the user's to fix: exit 2 naming the path, not an internal error.
touch "$tmp/afile"
msg=$("$nerp" datagen --config "$config" --out "$tmp/afile/x" -q --problems 1 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "a file in the way of --out: exit $rc, expected 2: $msg"
grep -q "afile.*Not a directory" <<<"$msg" || fail "file-in-the-way error unclear: $msg"
# More workers than cores: allowed, with a warning.
msg=$("$nerp" datagen "${small[@]}" --seed 3 --jobs 64 --out "$tmp/many-jobs" 2>&1) || fail "--jobs 64 failed: $msg"
grep -q "64 threads on a machine with" <<<"$msg" || fail "no oversubscription warning: $msg"
printf 'scene:\n  num_objects: 3\n  tabel_size_x: [0.6, 0.9]\n' >"$tmp/typo.yaml"
msg=$("$nerp" datagen --config "$tmp/typo.yaml" --out "$tmp/never" 2>&1) && fail "unknown key in file accepted"
grep -q "typo.yaml: unknown key 'scene.tabel_size_x'" <<<"$msg" || fail "unknown-key error unclear: $msg"

# Bench, quickly.
out=$("$nerp" bench datagen --config "$config" --problems 4 --jobs 2 --views 2 --accuracy-scenes 2 \
      scene.num_objects=3 datagen.render_scale=0.25 2>&1) || fail "bench datagen failed: $out"
for word in "M rays/s" "views/s" "problems/s" "projected" "peak memory" "per 1000" "centroid"; do
  grep -q "$word" <<<"$out" || fail "bench report lacks '$word': $out"
done

for sub in "datagen" "render" "bench datagen"; do
  # shellcheck disable=SC2086
  "$nerp" $sub --help | grep -q -- "--" || fail "$sub --help is empty"
done
"$nerp" datagen --help | grep -q -- "--jobs" || fail "datagen --help does not list --jobs"
echo "datagen: ok"
