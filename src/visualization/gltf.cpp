// glTF export of an animated mode through assimp (see animode.h for the scene layout).
#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

#include <cstdio>
#include <memory>

#include "flaps/visualization/animode.h"

namespace flaps::visualization {

namespace {

aiMesh* lineMesh(const Eigen::MatrixX3d& p, const std::vector<std::pair<int, int>>& seg, unsigned material,
                 const std::string& name) {
  auto* m = new aiMesh();
  m->mName = aiString(name);
  m->mMaterialIndex = material;
  m->mNumVertices = static_cast<unsigned>(p.rows());
  m->mVertices = new aiVector3D[m->mNumVertices];
  for (unsigned i = 0; i < m->mNumVertices; ++i)
    m->mVertices[i] = aiVector3D(static_cast<ai_real>(p(i, 0)), static_cast<ai_real>(p(i, 1)),
                                 static_cast<ai_real>(p(i, 2)));
  if (!seg.empty()) {
    m->mPrimitiveTypes = aiPrimitiveType_LINE;
    m->mNumFaces = static_cast<unsigned>(seg.size());
    m->mFaces = new aiFace[m->mNumFaces];
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      m->mFaces[f].mNumIndices = 2;
      m->mFaces[f].mIndices = new unsigned[2]{static_cast<unsigned>(seg[f].first), static_cast<unsigned>(seg[f].second)};
    }
  } else {
    m->mPrimitiveTypes = aiPrimitiveType_POINT;
    m->mNumFaces = m->mNumVertices;
    m->mFaces = new aiFace[m->mNumFaces];
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      m->mFaces[f].mNumIndices = 1;
      m->mFaces[f].mIndices = new unsigned[1]{f};
    }
  }
  return m;
}

aiMaterial* material(const char* name, const Rgb& c) {
  auto* mat = new aiMaterial();
  aiString n(name);
  mat->AddProperty(&n, AI_MATKEY_NAME);
  aiColor4D col(static_cast<ai_real>(c.r), static_cast<ai_real>(c.g), static_cast<ai_real>(c.b), 1);
  mat->AddProperty(&col, 1, AI_MATKEY_COLOR_DIFFUSE);
  mat->AddProperty(&col, 1, AI_MATKEY_BASE_COLOR);
  return mat;
}

}  // namespace

void writeGltf(const ModeModel& m, const AnimationOptions& opt, const std::string& path) {
  const std::string ext = extensionOf(path);
  const char* format = ext == "gltf" ? "gltf2" : ext == "glb" ? "glb2" : nullptr;
  if (!format) throw Error("glTF output needs a .gltf or .glb file name, not " + path);
  if (m.nodes.rows() == 0) throw Error("animated mode: the model has no nodes");
  const auto frames = animationFrames(m, opt);
  const auto seg = connectivitySegments(m);
  const unsigned N = static_cast<unsigned>(frames.size());

  auto scene = std::make_unique<aiScene>();
  scene->mNumMaterials = 2;
  scene->mMaterials = new aiMaterial*[2]{material("undeformed", {0.6, 0.6, 0.6}), material("deformed", {0.8, 0.1, 0.1})};
  scene->mNumMeshes = N + 1;
  scene->mMeshes = new aiMesh*[N + 1];
  scene->mMeshes[0] = lineMesh(m.nodes, seg, 0, "undeformed");
  char name[32];
  for (unsigned k = 0; k < N; ++k) {
    std::snprintf(name, sizeof name, "frame_%03u", k);
    scene->mMeshes[k + 1] = lineMesh(frames[k], seg, 1, name);
  }
  auto* root = new aiNode(m.title.empty() ? std::string("mode") : m.title);
  scene->mRootNode = root;
  root->mNumChildren = N + 1;
  root->mChildren = new aiNode*[N + 1];
  for (unsigned k = 0; k <= N; ++k) {
    if (k == 0) std::snprintf(name, sizeof name, "undeformed");
    else std::snprintf(name, sizeof name, "frame_%03u", k - 1);
    auto* node = new aiNode(name);
    node->mParent = root;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{k};
    root->mChildren[k] = node;
  }
  // One frame visible at a time: scale 1 during its slot, 0 otherwise. Keys a
  // small fraction of a slot apart make the linear interpolation a step.
  auto* anim = new aiAnimation();
  anim->mName = aiString("motion");
  anim->mTicksPerSecond = 1000;
  const double D = 2000, d = D / N, eps = d * 1e-3;  // one period in two seconds
  anim->mDuration = D;
  anim->mNumChannels = N;
  anim->mChannels = new aiNodeAnim*[N];
  for (unsigned k = 0; k < N; ++k) {
    std::vector<std::pair<double, double>> keys;
    const double a = k * d, b = (k + 1) * d;
    if (k > 0) { keys.push_back({0, 0}); keys.push_back({a - eps, 0}); }
    keys.push_back({a, 1});
    keys.push_back({b - eps, 1});
    if (k + 1 < N) { keys.push_back({b, 0}); keys.push_back({D, 0}); }
    auto* ch = new aiNodeAnim();
    std::snprintf(name, sizeof name, "frame_%03u", k);
    ch->mNodeName = aiString(name);
    ch->mNumScalingKeys = static_cast<unsigned>(keys.size());
    ch->mScalingKeys = new aiVectorKey[keys.size()];
    for (size_t i = 0; i < keys.size(); ++i) {
      const auto s = static_cast<ai_real>(keys[i].second);
      ch->mScalingKeys[i] = aiVectorKey(keys[i].first, aiVector3D(s, s, s));
    }
    // Translation and rotation stay at rest; some viewers want all three paths.
    ch->mNumPositionKeys = 1;
    ch->mPositionKeys = new aiVectorKey[1]{aiVectorKey(0, aiVector3D(0, 0, 0))};
    ch->mNumRotationKeys = 1;
    ch->mRotationKeys = new aiQuatKey[1]{aiQuatKey(0, aiQuaternion())};
    anim->mChannels[k] = ch;
  }
  scene->mNumAnimations = 1;
  scene->mAnimations = new aiAnimation*[1]{anim};

  Assimp::Exporter ex;
  if (ex.Export(scene.get(), format, path) != aiReturn_SUCCESS)
    throw Error("glTF export to " + path + " failed: " + ex.GetErrorString());
}

}  // namespace flaps::visualization
