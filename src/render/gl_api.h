// The OpenGL 3.3 core functions the renderer calls, loaded through the context backend into
// a table (no global function pointers): call them as gl->Clear(...).
#pragma once

#include <stddef.h>

#include <GL/glcorearb.h>

#include "gl_context.h"

// X(type, member, GL name) for every function the renderer uses
#define GL_API_FUNCS(X)                                                                            \
    X(PFNGLGETSTRINGPROC, GetString, glGetString)                                                  \
    X(PFNGLGETINTEGERVPROC, GetIntegerv, glGetIntegerv)                                            \
    X(PFNGLGETERRORPROC, GetError, glGetError)                                                     \
    X(PFNGLVIEWPORTPROC, Viewport, glViewport)                                                     \
    X(PFNGLCLEARCOLORPROC, ClearColor, glClearColor)                                               \
    X(PFNGLCLEARPROC, Clear, glClear)                                                              \
    X(PFNGLENABLEPROC, Enable, glEnable)                                                           \
    X(PFNGLDISABLEPROC, Disable, glDisable)                                                        \
    X(PFNGLBLENDFUNCPROC, BlendFunc, glBlendFunc)                                                  \
    X(PFNGLFINISHPROC, Finish, glFinish)                                                           \
    X(PFNGLPIXELSTOREIPROC, PixelStorei, glPixelStorei)                                            \
    X(PFNGLREADBUFFERPROC, ReadBuffer, glReadBuffer)                                               \
    X(PFNGLREADPIXELSPROC, ReadPixels, glReadPixels)                                               \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers, glGenFramebuffers)                                \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers, glDeleteFramebuffers)                       \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer, glBindFramebuffer)                                \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer, glFramebufferRenderbuffer)        \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus, glCheckFramebufferStatus)           \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer, glBlitFramebuffer)                                \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers, glGenRenderbuffers)                             \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers, glDeleteRenderbuffers)                    \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer, glBindRenderbuffer)                             \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage, glRenderbufferStorage)                    \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample,                     \
      glRenderbufferStorageMultisample)                                                            \
    X(PFNGLCREATESHADERPROC, CreateShader, glCreateShader)                                         \
    X(PFNGLSHADERSOURCEPROC, ShaderSource, glShaderSource)                                         \
    X(PFNGLCOMPILESHADERPROC, CompileShader, glCompileShader)                                      \
    X(PFNGLGETSHADERIVPROC, GetShaderiv, glGetShaderiv)                                            \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog, glGetShaderInfoLog)                             \
    X(PFNGLDELETESHADERPROC, DeleteShader, glDeleteShader)                                         \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram, glCreateProgram)                                      \
    X(PFNGLATTACHSHADERPROC, AttachShader, glAttachShader)                                         \
    X(PFNGLDETACHSHADERPROC, DetachShader, glDetachShader)                                         \
    X(PFNGLLINKPROGRAMPROC, LinkProgram, glLinkProgram)                                            \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv, glGetProgramiv)                                         \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog, glGetProgramInfoLog)                          \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram, glDeleteProgram)                                      \
    X(PFNGLUSEPROGRAMPROC, UseProgram, glUseProgram)                                               \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation, glGetUniformLocation)                       \
    X(PFNGLUNIFORM1IPROC, Uniform1i, glUniform1i)                                                  \
    X(PFNGLUNIFORM2FPROC, Uniform2f, glUniform2f)                                                  \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays, glGenVertexArrays)                                \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays, glDeleteVertexArrays)                       \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray, glBindVertexArray)                                \
    X(PFNGLGENBUFFERSPROC, GenBuffers, glGenBuffers)                                               \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers, glDeleteBuffers)                                      \
    X(PFNGLBINDBUFFERPROC, BindBuffer, glBindBuffer)                                               \
    X(PFNGLBUFFERDATAPROC, BufferData, glBufferData)                                               \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer, glVertexAttribPointer)                    \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray, glEnableVertexAttribArray)        \
    X(PFNGLDRAWARRAYSPROC, DrawArrays, glDrawArrays)                                               \
    X(PFNGLGENTEXTURESPROC, GenTextures, glGenTextures)                                            \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures, glDeleteTextures)                                   \
    X(PFNGLBINDTEXTUREPROC, BindTexture, glBindTexture)                                            \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture, glActiveTexture)                                      \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D, glTexImage2D)                                               \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri, glTexParameteri)

typedef struct {
#define GL_API_MEMBER(type, member, name) type member;
    GL_API_FUNCS(GL_API_MEMBER)
#undef GL_API_MEMBER
} GlApi;

// fill gl from the current context. Returns 0, or -1 naming the first missing function.
int gl_api_load(GlApi *gl, GlContext *ctx, char *err, size_t errsz);
