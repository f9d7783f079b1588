// SPDX-License-Identifier: GPL-3.0-or-later
// The glTF document checked before tinygltf reads it (docs/meshes.md, "Bad input"): the types the
// glTF 2.0 schema gives the properties we read, as the Khronos validator's TYPE_MISMATCH and
// VALUE_NOT_IN_LIST checks do. tinygltf skips a property of the wrong type without a word (a node's
// "translation": "up" was read as no translation), and its recursive copy of "extras" overflowed the
// stack on deeply nested arrays.
#include "gltf_check.h"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "serpentine/core/error.h"

namespace serpentine {
namespace {

using Json = nlohmann::json;

constexpr int kMaxDepth = 64;  // the glTF schema nests objects 6 deep; extras may nest a little

class Check {
 public:
  explicit Check(std::string source) : source_(std::move(source)) {}

  void document(const Json& j) {
    if (!j.is_object()) fail("", "a JSON object expected at the top");
    const Json* asset = object(j, "asset", "");
    if (!asset) fail("/asset", "an asset object expected (glTF 2.0 requires it)");
    const std::string version = string(*asset, "version", "/asset").value_or("");
    if (version.rfind("2.", 0) != 0) fail("/asset/version", "\"2.0\" expected, got \"" + version + "\"");
    for (const char* key : {"extensionsUsed", "extensionsRequired"})
      if (const Json* list = array(j, key, ""))
        for (std::size_t i = 0; i < list->size(); ++i)
          if (!(*list)[i].is_string()) fail(fmt::format("/{}/{}", key, i), "a string expected");
    if (const Json* required = array(j, "extensionsRequired", ""))
      for (const Json& e : *required)
        if (!supported_extension(e.get<std::string>()))
          fail("/extensionsRequired", "the required extension " + e.get<std::string>() + " is not supported");
    uint(j, "scene", "");
    each(j, "scenes", [&](const Json& s, const std::string& at) { uints(s, "nodes", at); });
    each(j, "nodes", [&](const Json& n, const std::string& at) {
      uints(n, "children", at);
      for (const char* key : {"mesh", "camera", "skin"}) uint(n, key, at);
      numbers(n, "matrix", at, 16);
      numbers(n, "translation", at, 3);
      numbers(n, "rotation", at, 4);
      numbers(n, "scale", at, 3);
      numbers(n, "weights", at, 0);
    });
    each(j, "meshes", [&](const Json& m, const std::string& at) {
      numbers(m, "weights", at, 0);
      const Json* primitives = array(m, "primitives", at);
      if (!primitives || primitives->empty()) fail(at + "/primitives", "a non-empty array expected");
      for (std::size_t i = 0; i < primitives->size(); ++i) {
        const Json& p = (*primitives)[i];
        const std::string here = fmt::format("{}/primitives/{}", at, i);
        if (!p.is_object()) fail(here, "an object expected");
        const Json* attributes = object(p, "attributes", here);
        if (!attributes) fail(here + "/attributes", "an object expected");
        for (const auto& [name, index] : attributes->items())
          if (!is_uint(index)) fail(here + "/attributes/" + name, "an accessor index expected");
        for (const char* key : {"indices", "material", "mode"}) uint(p, key, here);
        // Triangles come in threes (the validator's MESH_PRIMITIVE_INVALID... counts).
        const auto mode = p.value("mode", std::uint64_t(4));
        const Json* accessors = member(j, "accessors");
        auto count_of = [&](const Json& index) -> std::uint64_t {
          if (!accessors || !accessors->is_array() || !is_uint(index) ||
              index.get<std::uint64_t>() >= accessors->size())
            return 0;
          const Json& a = (*accessors)[index.get<std::size_t>()];
          const Json* count = a.is_object() ? member(a, "count") : nullptr;
          return count && is_uint(*count) ? count->get<std::uint64_t>() : 0;  // its own check follows
        };
        const std::uint64_t corners = p.contains("indices")              ? count_of(p["indices"])
                                      : attributes->contains("POSITION") ? count_of((*attributes)["POSITION"])
                                                                         : 0;
        if (mode == 4 && corners % 3 != 0)
          fail(here, fmt::format("triangles as a multiple of 3 corners expected, got {}", corners));
      }
    });
    each(j, "accessors", [&](const Json& a, const std::string& at) {
      for (const char* key : {"bufferView", "byteOffset"}) uint(a, key, at);
      const auto count = uint(a, "count", at);
      if (!count || *count < 1) fail(at + "/count", "a count of at least 1 expected");
      const auto component = uint(a, "componentType", at);
      static const std::set<std::uint64_t> components{5120, 5121, 5122, 5123, 5125, 5126};
      if (!component || !components.count(*component))
        fail(at + "/componentType", "one of 5120, 5121, 5122, 5123, 5125, 5126 expected");
      const auto type = string(a, "type", at);
      static const std::set<std::string> types{"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
      if (!type || !types.count(*type))
        fail(at + "/type", "SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4 expected");
      boolean(a, "normalized", at);
      numbers(a, "min", at, 0);
      numbers(a, "max", at, 0);
      if (a.contains("sparse"))
        fail(at + "/sparse", "sparse accessors are not supported; a plain accessor expected");
    });
    each(j, "bufferViews", [&](const Json& v, const std::string& at) {
      for (const char* key : {"buffer", "byteOffset", "target"}) uint(v, key, at);
      const auto length = uint(v, "byteLength", at);
      if (!length || *length < 1) fail(at + "/byteLength", "a length of at least 1 expected");
      if (const auto stride = uint(v, "byteStride", at);
          stride && (*stride < 4 || *stride > 252 || *stride % 4))
        fail(at + "/byteStride", "a stride from 4 to 252, a multiple of 4, expected");
    });
    each(j, "buffers", [&](const Json& b, const std::string& at) {
      const auto length = uint(b, "byteLength", at);
      if (!length || *length < 1) fail(at + "/byteLength", "a length of at least 1 expected");
      string(b, "uri", at);
    });
    // A view within its buffer's declared length (BUFFER_VIEW_TOO_LONG).
    if (const Json* views = member(j, "bufferViews"); views && views->is_array())
      for (std::size_t i = 0; i < views->size(); ++i) {
        const Json& v = (*views)[i];
        const Json* buffers = member(j, "buffers");
        const auto b = v.value("buffer", std::uint64_t(0));
        if (!buffers || !buffers->is_array() || b >= buffers->size())
          fail(fmt::format("/bufferViews/{}/buffer", i), "a buffer index expected");
        const double end =
            double(v.value("byteOffset", std::uint64_t(0))) + double(v.value("byteLength", std::uint64_t(0)));
        const double length = double((*buffers)[b].value("byteLength", std::uint64_t(0)));
        if (end > length)
          fail(fmt::format("/bufferViews/{}", i),
               fmt::format("a view within its buffer's {:.0f} bytes expected, it ends at {:.0f}", length,
                           end));
      }
    each(j, "materials", [&](const Json& m, const std::string& at) {
      if (const Json* pbr = object(m, "pbrMetallicRoughness", at)) {
        const std::string here = at + "/pbrMetallicRoughness";
        numbers(*pbr, "baseColorFactor", here, 4);
        number(*pbr, "metallicFactor", here);
        number(*pbr, "roughnessFactor", here);
        texture_info(*pbr, "baseColorTexture", here);
        texture_info(*pbr, "metallicRoughnessTexture", here);
      }
      for (const char* key : {"normalTexture", "occlusionTexture", "emissiveTexture"})
        texture_info(m, key, at);
      if (const Json* t = object(m, "normalTexture", at)) number(*t, "scale", at + "/normalTexture");
      if (const Json* t = object(m, "occlusionTexture", at)) number(*t, "strength", at + "/occlusionTexture");
      numbers(m, "emissiveFactor", at, 3);
      string(m, "alphaMode", at);
      number(m, "alphaCutoff", at);
      boolean(m, "doubleSided", at);
    });
    each(j, "textures", [&](const Json& t, const std::string& at) {
      for (const char* key : {"source", "sampler"}) uint(t, key, at);
    });
    each(j, "images", [&](const Json& i, const std::string& at) {
      string(i, "uri", at);
      string(i, "mimeType", at);
      uint(i, "bufferView", at);
    });
    each(j, "samplers", [&](const Json& s, const std::string& at) {
      for (const char* key : {"magFilter", "minFilter", "wrapS", "wrapT"}) uint(s, key, at);
    });
    each(j, "cameras", [&](const Json& c, const std::string& at) {
      const auto type = string(c, "type", at);
      if (!type || (*type != "perspective" && *type != "orthographic"))
        fail(at + "/type", "\"perspective\" or \"orthographic\" expected");
      for (const char* kind : {"perspective", "orthographic"})
        if (const Json* p = object(c, kind, at))
          for (const char* key : {"yfov", "aspectRatio", "znear", "zfar", "xmag", "ymag"})
            number(*p, key, at + "/" + kind);
    });
  }

 private:
  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw InputError(source_, "glTF " + (pointer.empty() ? std::string("/") : pointer), what);
  }

  static bool supported_extension(const std::string& name) {
    // Read by the reader (texture transforms and unlit are read as plain materials).
    return name == "KHR_materials_emissive_strength" || name == "KHR_texture_transform" ||
           name == "KHR_materials_unlit";
  }

  static bool is_uint(const Json& v) {
    return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
  }

  // Every element of j[key] (an array of objects, when present) given to f with its pointer.
  template <class F>
  void each(const Json& j, const char* key, F&& f) {
    const Json* list = array(j, key, "");
    if (!list) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const std::string at = fmt::format("/{}/{}", key, i);
      const Json& item = (*list)[i];
      if (!item.is_object()) fail(at, "an object expected");
      common(item, at);
      f(item, at);
    }
  }

  // What every glTF object may carry: a name string, extensions object.
  void common(const Json& j, const std::string& at) {
    string(j, "name", at);
    extensions(j, at);
  }
  // Every extension's value is an object (the validator's TYPE_MISMATCH on "KHR_...": "text").
  void extensions(const Json& j, const std::string& at) {
    if (const Json* e = object(j, "extensions", at))
      for (const auto& [name, value] : e->items())
        if (!value.is_object())
          fail(at + "/extensions/" + name, fmt::format("an object expected, got {}", value.type_name()));
  }

  const Json* member(const Json& j, const char* key) const {
    const auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
  }
  const Json* object(const Json& j, const char* key, const std::string& at) {
    const Json* v = member(j, key);
    if (v && !v->is_object()) fail(at + "/" + key, fmt::format("an object expected, got {}", v->type_name()));
    return v;
  }
  const Json* array(const Json& j, const char* key, const std::string& at) {
    const Json* v = member(j, key);
    if (v && !v->is_array()) fail(at + "/" + key, fmt::format("an array expected, got {}", v->type_name()));
    return v;
  }
  std::optional<std::string> string(const Json& j, const char* key, const std::string& at) {
    const Json* v = member(j, key);
    if (!v) return std::nullopt;
    if (!v->is_string()) fail(at + "/" + key, fmt::format("a string expected, got {}", v->type_name()));
    return v->get<std::string>();
  }
  std::optional<std::uint64_t> uint(const Json& j, const char* key, const std::string& at) {
    const Json* v = member(j, key);
    if (!v) return std::nullopt;
    if (!is_uint(*v))
      fail(at + "/" + key,
           fmt::format("a whole number of 0 or more expected, got {}", v->dump().substr(0, 40)));
    return v->get<std::uint64_t>();
  }
  void number(const Json& j, const char* key, const std::string& at) {
    const Json* v = member(j, key);
    if (v && !v->is_number()) fail(at + "/" + key, fmt::format("a number expected, got {}", v->type_name()));
  }
  void boolean(const Json& j, const char* key, const std::string& at) {
    const Json* v = member(j, key);
    if (v && !v->is_boolean())
      fail(at + "/" + key, fmt::format("true or false expected, got {}", v->type_name()));
  }
  void uints(const Json& j, const char* key, const std::string& at) {
    if (const Json* list = array(j, key, at))
      for (std::size_t i = 0; i < list->size(); ++i)
        if (!is_uint((*list)[i])) fail(fmt::format("{}/{}/{}", at, key, i), "an index expected");
  }
  // j[key], when present: an array of `size` numbers (0: any length).
  void numbers(const Json& j, const char* key, const std::string& at, std::size_t size) {
    const Json* list = array(j, key, at);
    if (!list) return;
    if (size && list->size() != size)
      fail(at + "/" + key, fmt::format("{} numbers expected, got {}", size, list->size()));
    for (std::size_t i = 0; i < list->size(); ++i)
      if (!(*list)[i].is_number()) fail(fmt::format("{}/{}/{}", at, key, i), "a number expected");
  }
  void texture_info(const Json& j, const char* key, const std::string& at) {
    const Json* t = object(j, key, at);
    if (!t) return;
    const std::string here = at + "/" + key;
    if (!uint(*t, "index", here)) fail(here + "/index", "a texture index expected");
    uint(*t, "texCoord", here);
    extensions(*t, here);
  }

  std::string source_;
};

// The JSON text of a .gltf, or a .glb's first chunk.
std::string json_text(const std::string& bytes, const std::string& source) {
  if (bytes.size() < 4 || bytes.compare(0, 4, "glTF") != 0) return bytes;
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 20) throw InputError(source, "glb", "a 12-byte header and a JSON chunk expected");
  if (u32(4) != 2) throw InputError(source, "glb", fmt::format("version 2 expected, got {}", u32(4)));
  if (u32(8) != bytes.size())
    throw InputError(source, "glb",
                     fmt::format("a length of {} bytes (the file's) expected, got {}", bytes.size(), u32(8)));
  const std::uint32_t length = u32(12);
  if (u32(16) != 0x4E4F534Au || std::uint64_t(length) + 20 > bytes.size())
    throw InputError(source, "glb", "a JSON chunk within the file expected first");
  return bytes.substr(20, length);
}

}  // namespace

void check_gltf_document(const std::string& bytes, const std::string& source) {
  const std::string text = json_text(bytes, source);
  // Nesting first, outside strings: tinygltf copies extras recursively.
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxDepth)
        throw InputError(source, "glTF", fmt::format("JSON nested at most {} deep expected", kMaxDepth));
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {
    throw InputError(source, "glTF", std::string("valid JSON expected: ") + e.what());
  }
  Check(source).document(j);
}

}  // namespace serpentine
