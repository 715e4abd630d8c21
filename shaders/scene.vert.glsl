// quadtether scene: every shape is a quad (two triangles) positioned in pixels, y down.
// The fragment shader evaluates the shape's signed distance in its own local frame.
#version 330 core

layout(location = 0) in vec2 a_pos;    // position [px], origin top left, y down
layout(location = 1) in vec2 a_local;  // shape-local coordinates [px], or atlas uv for text
layout(location = 2) in vec4 a_param;  // shape parameters [px]; w = shape kind
layout(location = 3) in vec4 a_color;  // straight-alpha colour

uniform vec2 u_size; // framebuffer size [px]

out vec2 v_local;
out vec3 v_param;
flat out int v_kind;
out vec4 v_color;

void main() {
    v_local = a_local;
    v_param = a_param.xyz;
    v_kind = int(a_param.w + 0.5);
    v_color = a_color;
    // pixel row 0 goes to the first row glReadPixels returns, so images come out top first
    gl_Position = vec4(a_pos / u_size * 2.0 - 1.0, 0.0, 1.0);
}
