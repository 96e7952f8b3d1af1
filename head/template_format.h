#pragma once
// The on-disk form of the derived template (internal to head/ and its tools).
//   <asset dir>/template/head.obj         positions (m), corner UVs, one "g <part>" per part
//   <asset dir>/template/derivation.json  counts, geometry hash, eyeball centres, origin shift
//   <asset dir>/template/annotations.json the committed head/annotations/*.json, merged
//   <asset dir>/template/skin.png, eye.png
// Positions are written with 6 decimals (1 um); the geometry hash is taken over those rounded
// values, so the writer and every reader agree on it.

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "core/mesh.h"

namespace ph::head_internal {

// FNV-1a 64 over positions rounded to 1 um, triangles and face parts. Stable across runs and
// machines; annotations record it because their vertex indices are valid only for one geometry.
uint64_t geometryHash(const Mesh& mesh);
std::string hashToHex(uint64_t hash);

// Rounds every position to 1 um (what writeTemplateObj stores).
void roundPositions(Mesh& mesh);

Status writeTemplateObj(const Mesh& mesh, const std::filesystem::path& path);
// Errors: IO_ERROR (unreadable), ASSET_CORRUPT (malformed).
Expected<Mesh> readTemplateObj(const std::filesystem::path& path);

// Writes via a temporary file and a rename, so concurrent builds never see half a file.
Status writeFileAtomic(const std::filesystem::path& path, const std::string& bytes);

}  // namespace ph::head_internal
