// The basic geometric types every library shares: Vec2, Vec3, Box3 and an affine Transform, after
// pbrt-v4's util/vecmath.h. Header-only and at the bottom of the build (format, baker, runtime,
// scene and tools all use it), so that no library writes its own vectors again.
//
// Points, directions, normals and colours are all Vec3: the renderer's shading code mixes them in
// the same expressions (a colour times a cosine, a point plus a scaled direction), and the bakes
// and renders are byte-identical across this one type. The one place a distinct rule matters, a
// normal under a transform, is a distinct function (Transform::Normal).
#pragma once

#include <cmath>
#include <type_traits>

namespace svolod {

template <typename T>
struct Vec2 {
  T x{}, y{};
  constexpr Vec2() = default;
  constexpr Vec2(T x_, T y_) : x(x_), y(y_) {}
  constexpr T operator[](int i) const { return i == 0 ? x : y; }
  constexpr T& operator[](int i) { return i == 0 ? x : y; }
  friend constexpr bool operator==(const Vec2&, const Vec2&) = default;
};

template <typename T>
struct Vec3 {
  T x{}, y{}, z{};
  constexpr Vec3() = default;
  constexpr Vec3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
  // Axis i = 0, 1, 2: the six-axis sampling and the octree address components by axis.
  constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

using Vec2f = Vec2<float>;
using Vec3f = Vec3<float>;
using Vec3d = Vec3<double>;
// Vertex buffers of Vec3f go to Embree as RTC_FORMAT_FLOAT3 and to files as three floats.
static_assert(sizeof(Vec3f) == 3 * sizeof(float) && sizeof(Vec2f) == 2 * sizeof(float));

template <typename T>
constexpr Vec3<T> operator+(Vec3<T> a, Vec3<T> b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename T>
constexpr Vec3<T> operator-(Vec3<T> a, Vec3<T> b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename T>
constexpr Vec3<T> operator-(Vec3<T> a) {
  return {-a.x, -a.y, -a.z};
}
// Componentwise: colours times colours, and scale vectors.
template <typename T>
constexpr Vec3<T> operator*(Vec3<T> a, Vec3<T> b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
template <typename T>
constexpr Vec3<T> operator*(Vec3<T> a, std::type_identity_t<T> s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <typename T>
constexpr Vec3<T> operator*(std::type_identity_t<T> s, Vec3<T> a) {
  return a * s;
}
template <typename T>
constexpr Vec3<T> operator/(Vec3<T> a, std::type_identity_t<T> s) {
  return {a.x / s, a.y / s, a.z / s};
}
template <typename T>
constexpr Vec3<T>& operator+=(Vec3<T>& a, Vec3<T> b) {
  return a = a + b;
}
template <typename T>
constexpr Vec3<T>& operator-=(Vec3<T>& a, Vec3<T> b) {
  return a = a - b;
}
template <typename T>
constexpr Vec3<T>& operator*=(Vec3<T>& a, Vec3<T> b) {
  return a = a * b;
}
template <typename T>
constexpr Vec3<T>& operator*=(Vec3<T>& a, std::type_identity_t<T> s) {
  return a = a * s;
}

template <typename T>
constexpr T Dot(Vec3<T> a, Vec3<T> b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
constexpr Vec3<T> Cross(Vec3<T> a, Vec3<T> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
T Length(Vec3<T> a) {
  return std::sqrt(Dot(a, a));
}
// Divides by the length: a zero vector gives NaNs, so callers that may see one test first.
template <typename T>
Vec3<T> Normalize(Vec3<T> a) {
  return a / Length(a);
}
template <typename T>
constexpr T MaxComponent(Vec3<T> a) {
  return a.x > a.y ? (a.x > a.z ? a.x : a.z) : (a.y > a.z ? a.y : a.z);
}
template <typename T>
constexpr Vec3<T> Min(Vec3<T> a, Vec3<T> b) {
  return {a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z};
}
template <typename T>
constexpr Vec3<T> Max(Vec3<T> a, Vec3<T> b) {
  return {a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z};
}
template <typename To, typename From>
constexpr Vec3<To> Cast(Vec3<From> a) {
  return {static_cast<To>(a.x), static_cast<To>(a.y), static_cast<To>(a.z)};
}

// An axis-aligned box; min = max = 0 until something is added.
template <typename T>
struct Box3 {
  Vec3<T> min, max;
  constexpr Vec3<T> Diagonal() const { return max - min; }
};
using Box3f = Box3<float>;
using Box3d = Box3<double>;

// Affine object-to-world transform, row-major 3x4: world = M * (x, y, z, 1). The layout is
// Embree's RTC_FORMAT_FLOAT3X4_ROW_MAJOR, so an instance takes &m[0][0] as it is.
struct Transform {
  float m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  static constexpr Transform Identity() { return {}; }
  constexpr Vec3f Point(Vec3f p) const {
    return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
            m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
            m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
  }
  constexpr Vec3f Vector(Vec3f v) const {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  // cof(M) n for the linear part M: the inverse transpose times det(M), so no inverse is formed.
  // Its length is the area scale of a surface whose unit normal is n.
  constexpr Vec3f CofactorTimes(Vec3f n) const {
    return Cross(Column(1), Column(2)) * n.x + Cross(Column(2), Column(0)) * n.y +
           Cross(Column(0), Column(1)) * n.z;
  }
  // A normal transforms by the inverse transpose: cof(M) n up to the factor det(M), whose sign
  // still matters (det < 0 mirrors). Normalized.
  Vec3f Normal(Vec3f n) const {
    const Vec3f out = CofactorTimes(n);
    return Normalize(Determinant() < 0 ? -out : out);
  }
  // det(M) of the linear part, c0 . (c1 x c2).
  constexpr float Determinant() const { return Dot(Column(0), Cross(Column(1), Column(2))); }
  constexpr Vec3f Column(int c) const { return {m[0][c], m[1][c], m[2][c]}; }
};

}  // namespace svolod
