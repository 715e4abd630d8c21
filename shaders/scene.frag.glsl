// quadtether scene: analytic anti-aliasing. Each kind of shape has a signed distance d in
// pixels (negative inside); coverage is a one-pixel ramp across the edge.
// The file is compiled three times, with PROGRAM_FLAT, PROGRAM_SHAPE or PROGRAM_TEXT
// defined: llvmpipe evaluates every branch for every pixel, so each program keeps only
// what its shapes need.
#version 330 core

in vec2 v_local;
in vec3 v_param;
flat in int v_kind;
in vec4 v_color;

out vec4 o_color; // premultiplied alpha

// straight-alpha colour times coverage, premultiplied
vec4 shade(float coverage) {
    float a = v_color.a * coverage;
    return vec4(v_color.rgb * a, a);
}

#if defined(PROGRAM_FLAT)

// fills with no edge to smooth: gradients, backgrounds
void main() {
    o_color = shade(1.0);
}

#elif defined(PROGRAM_TEXT)

uniform sampler2D u_atlas; // font distances, 0.5 on the outline, larger inside

// a glyph: p.x turns atlas units into pixels, p.y grows the outline (halo) [px]
void main() {
    float d = (0.5 - texture(u_atlas, v_local).r) * v_param.x - v_param.y;
    o_color = shade(clamp(0.5 - d, 0.0, 1.0));
}

#else // PROGRAM_SHAPE

const int KIND_CAPSULE = 1;  // segment along x: half length p.x, radius p.y
const int KIND_BOX = 2;      // rounded box: half extents p.xy, corner radius p.z
const int KIND_RING = 3;     // circle outline: radius p.x, half thickness p.y
const int KIND_TRIANGLE = 4; // isosceles, tip at the origin, base at y = p.y, half base p.x
const int KIND_STRIP = 5;    // polyline ribbon: y across it, half width p.x

float sd_capsule(vec2 p, float h, float r) {
    p.x = max(abs(p.x) - h, 0.0);
    return length(p) - r;
}

float sd_box(vec2 p, vec2 b, float r) {
    vec2 q = abs(p) - b + r;
    return length(max(q, 0.0)) + min(max(q.x, q.y), 0.0) - r;
}

float sd_triangle(vec2 p, vec2 q) {
    p.x = abs(p.x);
    vec2 a = p - q * clamp(dot(p, q) / dot(q, q), 0.0, 1.0);
    vec2 b = p - q * vec2(clamp(p.x / q.x, 0.0, 1.0), 1.0);
    float s = -sign(q.y);
    vec2 d = min(vec2(dot(a, a), s * (p.x * q.y - p.y * q.x)), vec2(dot(b, b), s * (p.y - q.y)));
    return -sqrt(d.x) * sign(d.y);
}

void main() {
    float d;
    if (v_kind == KIND_CAPSULE) {
        d = sd_capsule(v_local, v_param.x, v_param.y);
    } else if (v_kind == KIND_BOX) {
        d = sd_box(v_local, v_param.xy, v_param.z);
    } else if (v_kind == KIND_RING) {
        d = abs(length(v_local) - v_param.x) - v_param.y;
    } else if (v_kind == KIND_TRIANGLE) {
        d = sd_triangle(v_local, v_param.xy);
    } else {
        d = abs(v_local.y) - v_param.x; // KIND_STRIP
    }
    o_color = shade(clamp(0.5 - d, 0.0, 1.0));
}

#endif
