#include "gfx.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl_api.h"
#include "gl_context.h"

// a layer kept between frames in a framebuffer of its own (as many samples as the draw
// target), redrawn only when its shapes change
typedef struct {
    GLuint fbo, rbo;
    Batch cache; // what fbo holds (when valid)
    bool valid;
} Layer;

struct Gfx {
    GlContext *ctx;
    GlApi gl;
    int w, h, msaa;
    GLuint prog[PROG_COUNT], vao, vbo, atlas;
    GLuint fbo, rbo;       // single-sample target, read back
    GLuint fbo_ms, rbo_ms; // multisampled target, resolved into fbo (msaa > 0)
    Layer sky, bg;         // cached layers: the sky, then the world's background over it
    char renderer[128];
};

// --- shaders ---------------------------------------------------------------------------------

static char *read_text(const char *path, char *err, size_t errsz) {
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        snprintf(err, errsz, "%s: cannot read: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 12, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t k = fread(buf + n, 1, cap - n - 1, f);
        n += k;
        if (k == 0) {
            break;
        }
        if (n + 1 == cap) {
            if (cap >= (1u << 20)) {
                snprintf(err, errsz, "%s: larger than 1 MiB, not a shader", path);
                free(buf);
                fclose(f);
                return NULL;
            }
            char *nb = realloc(buf, cap * 2);
            if (nb == NULL) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    bool bad = ferror(f);
    fclose(f);
    if (buf == NULL || bad) {
        snprintf(err, errsz, "%s: cannot read", path);
        free(buf);
        return NULL;
    }
    buf[n] = '\0';
    return buf;
}

// "what failed" then the info log, each log line prefixed with the file name
static void log_error(char *err, size_t errsz, const char *path, const char *what,
                      const char *log) {
    size_t off = (size_t)snprintf(err, errsz, "%s: %s", path, what);
    const char *s = log;
    while (*s && off < errsz) {
        const char *e = strchr(s, '\n');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        if (len > 0) {
            int k = snprintf(err + off, errsz - off, "\n  %s: %.*s", path, (int)len, s);
            off += k > 0 ? (size_t)k : 0;
        }
        s += len + (e ? 1 : 0);
    }
}

// compile src (read from path) with "#define define" after its #version line; #line keeps
// the info log's line numbers those of the file
static GLuint compile(Gfx *g, GLenum type, const char *path, const char *src, const char *define,
                      char *err, size_t errsz) {
    // the #version line and everything before it come first
    const char *ver = strstr(src, "#version");
    const char *nl = ver ? strchr(ver, '\n') : NULL;
    size_t head = nl ? (size_t)(nl - src) + 1 : 0;
    int line = 1;
    for (size_t i = 0; i < head; i++) {
        line += src[i] == '\n';
    }
    char defs[128];
    snprintf(defs, sizeof defs, "#define %s 1\n#line %d\n", define, line);
    const GlApi *gl = &g->gl;
    GLuint sh = gl->CreateShader(type);
    const GLchar *srcs[3] = {src, defs, src + head};
    const GLint lens[3] = {(GLint)head, -1, -1};
    gl->ShaderSource(sh, 3, srcs, lens);
    gl->CompileShader(sh);
    GLint ok = 0;
    gl->GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096] = "";
        gl->GetShaderInfoLog(sh, sizeof log, NULL, log);
        char what[128];
        snprintf(what, sizeof what, "%s shader does not compile (built with %s)",
                 type == GL_VERTEX_SHADER ? "vertex" : "fragment", define);
        log_error(err, errsz, path, what, log);
        gl->DeleteShader(sh);
        return 0;
    }
    return sh;
}

static const char *const prog_defines[PROG_COUNT] = {"PROGRAM_FLAT", "PROGRAM_SHAPE",
                                                     "PROGRAM_TEXT"};

static int build_programs(Gfx *g, const char *dir, char *err, size_t errsz) {
    const GlApi *gl = &g->gl;
    char vpath[4096], fpath[4096];
    snprintf(vpath, sizeof vpath, "%s/shaders/scene.vert.glsl", dir);
    snprintf(fpath, sizeof fpath, "%s/shaders/scene.frag.glsl", dir);
    char *vsrc = read_text(vpath, err, errsz);
    char *fsrc = vsrc ? read_text(fpath, err, errsz) : NULL;
    int rc = vsrc && fsrc ? 0 : -1;
    for (int p = 0; p < PROG_COUNT && rc == 0; p++) {
        GLuint vs = compile(g, GL_VERTEX_SHADER, vpath, vsrc, prog_defines[p], err, errsz);
        if (vs == 0) {
            rc = -1;
            break;
        }
        GLuint fs = compile(g, GL_FRAGMENT_SHADER, fpath, fsrc, prog_defines[p], err, errsz);
        if (fs == 0) {
            gl->DeleteShader(vs);
            rc = -1;
            break;
        }
        GLuint prog = gl->CreateProgram();
        g->prog[p] = prog;
        gl->AttachShader(prog, vs);
        gl->AttachShader(prog, fs);
        gl->LinkProgram(prog);
        gl->DetachShader(prog, vs);
        gl->DetachShader(prog, fs);
        gl->DeleteShader(vs);
        gl->DeleteShader(fs);
        GLint ok = 0;
        gl->GetProgramiv(prog, GL_LINK_STATUS, &ok);
        if (!ok) {
            char log[4096] = "", what[4400];
            gl->GetProgramInfoLog(prog, sizeof log, NULL, log);
            snprintf(what, sizeof what, "shaders do not link (with %s, together with %s)",
                     prog_defines[p], vpath);
            log_error(err, errsz, fpath, what, log);
            rc = -1;
            break;
        }
        // uniforms: the frame size everywhere, the atlas on unit 0 for text
        gl->UseProgram(prog);
        gl->Uniform2f(gl->GetUniformLocation(prog, "u_size"), (GLfloat)g->w, (GLfloat)g->h);
        GLint ua = gl->GetUniformLocation(prog, "u_atlas");
        if (ua >= 0) {
            gl->Uniform1i(ua, 0);
        }
    }
    free(vsrc);
    free(fsrc);
    return rc;
}

// --- framebuffers -----------------------------------------------------------------------------

static int make_target(Gfx *g, GLuint *fbo, GLuint *rbo, int samples, char *err, size_t errsz) {
    const GlApi *gl = &g->gl;
    gl->GenFramebuffers(1, fbo);
    gl->GenRenderbuffers(1, rbo);
    gl->BindRenderbuffer(GL_RENDERBUFFER, *rbo);
    if (samples > 0) {
        gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, g->w, g->h);
    } else {
        gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, g->w, g->h);
    }
    gl->BindFramebuffer(GL_FRAMEBUFFER, *fbo);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, *rbo);
    GLenum st = gl->CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) {
        snprintf(err, errsz, "cannot make a %dx%d framebuffer%s (status 0x%x)", g->w, g->h,
                 samples > 0 ? " with multisampling" : "", (unsigned)st);
        return -1;
    }
    return 0;
}

// --- the renderer -----------------------------------------------------------------------------

Gfx *gfx_create(const GfxDesc *desc, const Font *font, char *err, size_t errsz) {
    Gfx *g = calloc(1, sizeof *g);
    if (g == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    g->w = desc->width;
    g->h = desc->height;
    g->msaa = desc->msaa;
    g->ctx = glctx_create(3, 3, err, errsz);
    if (g->ctx == NULL) {
        free(g);
        return NULL;
    }
    if (gl_api_load(&g->gl, g->ctx, err, errsz) != 0) {
        gfx_destroy(g);
        return NULL;
    }
    const GlApi *gl = &g->gl;
    const char *name = (const char *)gl->GetString(GL_RENDERER);
    snprintf(g->renderer, sizeof g->renderer, "%s", name ? name : "unknown");

    // the frame size and sample count this GL allows
    GLint max_size = 0, max_samples = 0;
    gl->GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    gl->GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    if (g->w > max_size || g->h > max_size) {
        snprintf(err, errsz, "%dx%d is larger than this OpenGL allows (%d)", g->w, g->h, max_size);
        gfx_destroy(g);
        return NULL;
    }
    if (g->msaa > max_samples) {
        snprintf(err, errsz,
                 "render.antialias: %d samples asked, %s allows at most %d (0 keeps the "
                 "analytic edges only)",
                 g->msaa, g->renderer, max_samples);
        gfx_destroy(g);
        return NULL;
    }
    if (build_programs(g, desc->data_dir, err, errsz) != 0 ||
        make_target(g, &g->fbo, &g->rbo, 0, err, errsz) != 0 ||
        make_target(g, &g->sky.fbo, &g->sky.rbo, g->msaa, err, errsz) != 0 ||
        make_target(g, &g->bg.fbo, &g->bg.rbo, g->msaa, err, errsz) != 0 ||
        (g->msaa > 0 && make_target(g, &g->fbo_ms, &g->rbo_ms, g->msaa, err, errsz) != 0)) {
        gfx_destroy(g);
        return NULL;
    }

    // the font atlas: one channel of distances, sampled bilinearly
    gl->GenTextures(1, &g->atlas);
    gl->ActiveTexture(GL_TEXTURE0);
    gl->BindTexture(GL_TEXTURE_2D, g->atlas);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_R8, font->atlas_w, font->atlas_h, 0, GL_RED,
                   GL_UNSIGNED_BYTE, font->atlas);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);

    // one vertex layout for every shape (batch.h Vertex)
    gl->GenVertexArrays(1, &g->vao);
    gl->BindVertexArray(g->vao);
    gl->GenBuffers(1, &g->vbo);
    gl->BindBuffer(GL_ARRAY_BUFFER, g->vbo);
    const GLsizei stride = sizeof(Vertex);
    gl->VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(Vertex, x));
    gl->VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(Vertex, u));
    gl->VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(Vertex, p));
    gl->VertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                            (const void *)offsetof(Vertex, rgba));
    for (GLuint i = 0; i < 4; i++) {
        gl->EnableVertexAttribArray(i);
    }

    gl->Enable(GL_BLEND);
    gl->BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    GLenum e = gl->GetError();
    if (e != GL_NO_ERROR) {
        snprintf(err, errsz, "OpenGL set-up failed (error 0x%x)", (unsigned)e);
        gfx_destroy(g);
        return NULL;
    }
    return g;
}

// upload b's vertices and draw its runs into the bound framebuffer
static void draw_batch(Gfx *g, const Batch *b) {
    const GlApi *gl = &g->gl;
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(b->n * sizeof(Vertex)), b->v, GL_STREAM_DRAW);
    for (size_t i = 0; i < b->nruns; i++) {
        const Run *r = &b->runs[i];
        gl->UseProgram(g->prog[r->prog]);
        gl->DrawArrays(GL_TRIANGLES, (GLint)r->first, (GLsizei)r->count);
    }
}

// does layer l hold exactly b? (vertices have no padding; runs are compared field by field)
static bool layer_same(const Layer *l, const Batch *b) {
    const Batch *c = &l->cache;
    if (!l->valid || c->n != b->n || c->nruns != b->nruns) {
        return false;
    }
    for (size_t i = 0; i < b->nruns; i++) {
        const Run *x = &c->runs[i], *y = &b->runs[i];
        if (x->prog != y->prog || x->first != y->first || x->count != y->count) {
            return false;
        }
    }
    return memcmp(c->v, b->v, b->n * sizeof *b->v) == 0;
}

// remember b as what layer l holds; false when memory runs out
static bool layer_store(Layer *l, const Batch *b) {
    Batch *c = &l->cache;
    l->valid = false;
    if (c->cap < b->n) {
        Vertex *v = realloc(c->v, b->n * sizeof *v);
        if (v == NULL) {
            return false;
        }
        c->v = v;
        c->cap = b->n;
    }
    if (c->runs_cap < b->nruns) {
        Run *r = realloc(c->runs, b->nruns * sizeof *r);
        if (r == NULL) {
            return false;
        }
        c->runs = r;
        c->runs_cap = b->nruns;
    }
    memcpy(c->v, b->v, b->n * sizeof *b->v);
    memcpy(c->runs, b->runs, b->nruns * sizeof *b->runs);
    c->n = b->n;
    c->nruns = b->nruns;
    l->valid = true;
    return true;
}

// copy the whole of framebuffer from into to (a memcpy in llvmpipe)
static void copy_fb(Gfx *g, GLuint from, GLuint to) {
    const GlApi *gl = &g->gl;
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, from);
    gl->BindFramebuffer(GL_DRAW_FRAMEBUFFER, to);
    gl->BlitFramebuffer(0, 0, g->w, g->h, 0, 0, g->w, g->h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
}

int gfx_draw(Gfx *g, const Batch *sky, const Batch *bg, const Batch *fg, uint8_t *rgba, char *err,
             size_t errsz) {
    const GlApi *gl = &g->gl;
    GLuint target = g->msaa > 0 ? g->fbo_ms : g->fbo;
    gl->Viewport(0, 0, g->w, g->h);
    gl->ClearColor(0.0f, 0.0f, 0.0f, 1.0f);

    // the layers are redrawn only when they changed, each over a copy of the one below; so
    // a frame's pixels are the same whether a copy was fresh or not
    if (!layer_same(&g->sky, sky)) {
        gl->BindFramebuffer(GL_FRAMEBUFFER, g->sky.fbo);
        gl->Clear(GL_COLOR_BUFFER_BIT);
        draw_batch(g, sky);
        g->bg.valid = false;
        if (!layer_store(&g->sky, sky)) {
            snprintf(err, errsz, "out of memory caching the sky");
            return -1;
        }
    }
    if (!layer_same(&g->bg, bg)) {
        copy_fb(g, g->sky.fbo, g->bg.fbo);
        gl->BindFramebuffer(GL_FRAMEBUFFER, g->bg.fbo);
        draw_batch(g, bg);
        if (!layer_store(&g->bg, bg)) {
            snprintf(err, errsz, "out of memory caching the background");
            return -1;
        }
    }
    copy_fb(g, g->bg.fbo, target);

    gl->BindFramebuffer(GL_FRAMEBUFFER, target);
    draw_batch(g, fg);
    if (g->msaa > 0) {
        // resolve the samples into the single-sample target
        copy_fb(g, g->fbo_ms, g->fbo);
    }
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, g->fbo);
    gl->ReadPixels(0, 0, g->w, g->h, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    GLenum e = gl->GetError();
    if (e != GL_NO_ERROR) {
        g->sky.valid = g->bg.valid = false;
        snprintf(err, errsz, "OpenGL error 0x%x while drawing a frame", (unsigned)e);
        return -1;
    }
    return 0;
}

const char *gfx_renderer_name(const Gfx *g) {
    return g->renderer;
}

void gfx_destroy(Gfx *g) {
    if (g == NULL) {
        return;
    }
    if (g->ctx && g->gl.DeleteProgram) {
        const GlApi *gl = &g->gl;
        for (int p = 0; p < PROG_COUNT; p++) {
            gl->DeleteProgram(g->prog[p]);
        }
        gl->DeleteBuffers(1, &g->vbo);
        gl->DeleteVertexArrays(1, &g->vao);
        gl->DeleteTextures(1, &g->atlas);
        gl->DeleteFramebuffers(1, &g->fbo);
        gl->DeleteRenderbuffers(1, &g->rbo);
        gl->DeleteFramebuffers(1, &g->fbo_ms);
        gl->DeleteRenderbuffers(1, &g->rbo_ms);
        Layer *layers[2] = {&g->sky, &g->bg};
        for (int i = 0; i < 2; i++) {
            gl->DeleteFramebuffers(1, &layers[i]->fbo);
            gl->DeleteRenderbuffers(1, &layers[i]->rbo);
        }
    }
    glctx_destroy(g->ctx);
    batch_fini(&g->sky.cache);
    batch_fini(&g->bg.cache);
    free(g);
}
